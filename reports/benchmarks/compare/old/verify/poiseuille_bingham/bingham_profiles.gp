set terminal pngcairo size 960,600 noenhanced font ',11'
set output 'bingham_profiles.png'
set datafile separator ','
set title 'Bingham (Eq. 21: tau0 120 Pa, eta0 1.5 Pa s, k 4 Pa s) against the two-zone profile'
set xlabel 'y [m]'
set ylabel 'u [m/s]'
set grid
set key outside right top
set arrow from first -5e-4, graph 0 to first -5e-4, graph 1 nohead dt 2
set arrow from first 5e-4, graph 0 to first 5e-4, graph 1 nohead dt 2
set label 'yield surface' at first 5.2e-4, graph 0.1
plot 'bingham_exact.csv' skip 1 using 1:2 with lines lw 2 title 'analytic', \
     'bingham_profile_10.csv' skip 1 using 1:2 with points lw 2 title 'SPH, 10 rows', \
     'bingham_profile_20.csv' skip 1 using 1:2 with points lw 2 title 'SPH, 20 rows', \
     'bingham_profile_40.csv' skip 1 using 1:2 with points lw 2 title 'SPH, 40 rows'
