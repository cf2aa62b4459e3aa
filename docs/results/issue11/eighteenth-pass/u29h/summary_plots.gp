set terminal pngcairo size 800,560 font ",11"
set output 'summary_intervention.png'
set multiplot layout 1,1 title "Intervention rate per round: DRC against absolute, same policy and scenes\nboxes: mean, whiskers: ± std over 3 seeds; numbers: DRC / absolute\ndashed: the paper's DRC = 0.70 × absolute"
set grid ytics
set style fill solid 0.85 border -1
set xlabel 'policy round (0 = pretrained)'
set ylabel 'intervention steps / steps'
set xrange [-0.5:2.5]
set xtics 0,1,2 scale 0
set yrange [0:0.495]
set key top right
set title 'harvest'
plot 'summary_intervention.dat' using ($2-0.18):(strcol(1) eq 'harvest' ? $3 : NaN):(0.34) with boxes lc rgb '#0072B2' title 'DRC', \
     '' using ($2-0.18):(strcol(1) eq 'harvest' && $4 > 0 ? $3-$4 : NaN):(0):(2*$4) with vectors heads size screen 0.006,90 lw 1.2 lc rgb 'black' notitle, \
     '' using ($2+0.18):(strcol(1) eq 'harvest' ? $5 : NaN):(0.34) with boxes lc rgb '#E69F00' title 'absolute', \
     '' using ($2+0.18):(strcol(1) eq 'harvest' && $6 > 0 ? $5-$6 : NaN):(0):(2*$6) with vectors heads size screen 0.006,90 lw 1.2 lc rgb 'black' notitle, \
     '' using ($2-0.35):(strcol(1) eq 'harvest' && $5 > 0 ? 0.70*$5 : NaN):(0.34):(0) with vectors nohead dt (6,3) lw 3 lc rgb 'black' title 'paper: DRC = 0.70 × absolute', \
     '' using 2:(strcol(1) eq 'harvest' && $7 >= 0 ? ($3+$4 > $5+$6 ? $3+$4 : $5+$6) + 0.495*0.03 : NaN):(sprintf('%.2f', $7)) with labels font ',10' notitle
unset multiplot
set terminal pngcairo size 900,560 font ",11"
set output 'summary_success.png'
set title "Full-success rate per round: full successes (score 1) / trials, pooled over 3 seeds\nbars: Wilson 95 % interval; hollow grey: the paper's success rate at rounds 0 and 3"
set grid ytics
set xlabel 'policy round (0 = pretrained)'
set ylabel 'full successes / trials'
set xrange [-0.5:3.5]
set xtics 0,1,3
set yrange [0:1.05]
set key outside right top
$paper << EOD
harvest 0 0.15
harvest 3 0.9
EOD
plot 'summary_success.dat' using ($2+0.00):(strcol(1) eq 'harvest' ? $5 : NaN):6:7 with yerrorbars lc rgb 'black' lw 1.5 pt 7 ps 1.3 notitle, \
     'summary_success.dat' using ($2+0.00):(strcol(1) eq 'harvest' ? $5 : NaN) with linespoints lc rgb 'black' lw 2 dt 1 pt 7 ps 1.3 title 'harvest', \
     $paper using ($2+0.00):(strcol(1) eq 'harvest' ? $3 : NaN) with points lc rgb '#808080' lw 2 pt 6 ps 2.2 title 'harvest, paper'
