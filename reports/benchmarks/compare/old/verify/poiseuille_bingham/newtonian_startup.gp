set terminal pngcairo size 960,600 noenhanced font ',11'
set output 'newtonian_startup.png'
set datafile separator ','
set title 'start-up against the series of Morris et al. 1997 (40 rows), t = 0.05, 0.1, 0.2, 0.5 s'
set xlabel 'y [m]'
set ylabel 'u [m/s]'
set grid
set key outside right top
plot 'newtonian_startup.csv' skip 1 using 2:4 with points pt 6 ps 1.5 lw 2 title 'series solution', \
     'newtonian_startup.csv' skip 1 using 2:3 with points pt 2 lw 2 title 'SPH'
