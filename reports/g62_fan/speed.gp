set terminal pngcairo size 960,600 noenhanced font ',11'
set output 'speed.png'
set datafile separator ','
set title 'G62 stand-in: largest and mean speed, and the paper''s peak of 32 m/s'
set xlabel 'time [s]'
set ylabel 'speed [m/s]'
set grid
set key outside right top
set arrow from graph 0, first 32 to graph 1, first 32 nohead dt 2 lc 'black'
plot 'front_dp3.33.csv' skip 1 using 1:4 with linespoints lw 2 title 'largest, dp 3.33 m', \
     'front_dp3.33.csv' skip 1 using 1:3 with linespoints lw 2 title 'mean, dp 3.33 m', \
     'front_dp2.4.csv' skip 1 using 1:4 with linespoints lw 2 title 'largest, dp 2.4 m', \
     'front_dp2.4.csv' skip 1 using 1:3 with linespoints lw 2 title 'mean, dp 2.4 m'
