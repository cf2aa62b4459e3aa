set terminal png size 900,600
set output 'summary_sweep.png'
set title 'DRC / absolute intervention steps (95 % bootstrap interval), paired scenes'
set xlabel 'DRC half-life (s)'
set ylabel 'DRC / absolute'
set logscale x
set key outside
set arrow from graph 0, first 0.7 to graph 1, first 0.7 nohead dt 2
set arrow from graph 0, first 1 to graph 1, first 1 nohead
plot 'summary_sweep.dat' index 0 using 1:2:3:4 with yerrorlines title 'harvest, settle x0', 'summary_sweep.dat' index 1 using 1:2:3:4 with yerrorlines title 'harvest, settle x1', 'summary_sweep.dat' index 2 using 1:2:3:4 with yerrorlines title 'harvest, settle x2', 'summary_sweep.dat' index 3 using 1:2:3:4 with yerrorlines title 'wipe, settle x0', 'summary_sweep.dat' index 4 using 1:2:3:4 with yerrorlines title 'wipe, settle x1', 'summary_sweep.dat' index 5 using 1:2:3:4 with yerrorlines title 'wipe, settle x2'
