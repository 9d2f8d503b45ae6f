set terminal pngcairo size 960,600 noenhanced font ',11'
set output 'hugoniot_rel_error.png'
set datafile separator ','
set title 'relative pressure error on the Hugoniot (gate 1e-10)'
set xlabel 'piston speed Up [m/s]'
set ylabel '|p - rho0 Us Up| / (rho0 Us Up)'
set grid
set key outside right top
set logscale y
set format y '%g'
set yrange [1e-18:1e-8]
set arrow from graph 0, first 1e-10 to graph 1, first 1e-10 nohead dt 2 lw 2
set label 'gate' at graph 0.02, first 2e-10
plot 'relative_error.csv' skip 1 using 1:2 with linespoints pt 6 lw 2 title 'Gamma0 = 0', \
     'relative_error.csv' skip 1 using 1:3 with linespoints pt 2 lw 2 title 'Gamma0 = 0.5', \
     'relative_error.csv' skip 1 using 1:4 with linespoints pt 1 lw 2 title 'Gamma0 = 2'
