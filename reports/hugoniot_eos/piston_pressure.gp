set terminal pngcairo size 960,600 noenhanced font ',11'
set output 'piston_pressure.png'
set datafile separator ','
set title 'piston-driven shock at 0.4 ms: SPH pressure against the Rankine-Hugoniot step'
set xlabel 'x [m]'
set ylabel 'pressure [Pa]'
set grid
set key outside right top
plot 'piston_exact.csv' skip 1 using 1:2 with lines lw 2 title 'exact (Us = 1497.9 m/s)', \
     'piston_profile.csv' skip 1 using 1:2 with points pt 7 ps 0.6 lw 2 title 'SPH (bin means)'
