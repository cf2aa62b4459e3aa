set terminal pngcairo size 900,500 font ",11"
set grid ytics
set key top right
set output 'summary_intervention.png'
set title 'Intervention rate per round, mean ± std over 3 seeds'
set ylabel 'intervention steps / steps'
set xlabel 'policy round (0 = pretrained)'
set style data histograms
set style histogram errorbars gap 2 lw 1
set style fill solid 0.6 border -1
set yrange [0:*]
plot for [t in "wipe"] 'summary_intervention.dat' using (strcol(1) eq t ? $3 : NaN):4:xtic(2) title t.' DRC', \
     for [t in "wipe"] '' using (strcol(1) eq t ? $5 : NaN):6 title t.' absolute'
set output 'summary_success.png'
set title 'Success rate per round, mean ± std over 3 seeds'
set style data yerrorlines
set xtics 1
set offsets 0.3, 0.3, 0, 0
set ylabel 'mean score'
set yrange [0:1.05]
plot for [t in "wipe"] 'summary_success.dat' using 2:(strcol(1) eq t ? $3 : NaN):4 title t lw 2 pt 7
