set terminal pngcairo size 960,600 noenhanced font ',11'
set output 'work_precision.png'
set datafile separator ','
set title 'work-precision: L2 error of the steady profile against wall time (10, 20, 40 rows)'
set xlabel 'wall time [s]'
set ylabel 'relative L2 error'
set grid
set key outside right top
set logscale x
set format x '%g'
set logscale y
set format y '%g'
plot 'work_precision.csv' skip 1 using 1:2 with linespoints pt 6 lw 2 title 'Newtonian', \
     'work_precision.csv' skip 1 using 3:4 with linespoints pt 2 lw 2 title 'Bingham (paper)', \
     'work_precision.csv' skip 1 using 5:6 with linespoints pt 4 lw 2 title 'Bingham plug, implicit'
