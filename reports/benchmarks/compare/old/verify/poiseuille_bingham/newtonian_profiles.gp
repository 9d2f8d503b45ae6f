set terminal pngcairo size 960,600 noenhanced font ',11'
set output 'newtonian_profiles.png'
set datafile separator ','
set title 'Newtonian Poiseuille flow: steady profiles against u = G (H^2 - y^2) / (2 mu)'
set xlabel 'y [m]'
set ylabel 'u [m/s]'
set grid
set key outside right top
plot 'newtonian_exact.csv' skip 1 using 1:2 with lines lw 2 title 'analytic', \
     'newtonian_profile_10.csv' skip 1 using 1:2 with points lw 2 title 'SPH, 10 rows', \
     'newtonian_profile_20.csv' skip 1 using 1:2 with points lw 2 title 'SPH, 20 rows', \
     'newtonian_profile_40.csv' skip 1 using 1:2 with points lw 2 title 'SPH, 40 rows'
