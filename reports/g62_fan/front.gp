set terminal pngcairo size 960,600 noenhanced font ',11'
set output 'front.png'
set datafile separator ','
set title 'G62 stand-in: front along the thalweg (the mouth at 1510 m)'
set xlabel 'time [s]'
set ylabel 'distance from the inflow [m]'
set grid
set key outside right top
set arrow from graph 0, first 1510 to graph 1, first 1510 nohead dt 2 lc 'black'
plot 'front_dp3.33.csv' skip 1 using 1:2 with linespoints lw 2 title 'dp 3.33 m', \
     'front_dp2.4.csv' skip 1 using 1:2 with linespoints lw 2 title 'dp 2.4 m'
