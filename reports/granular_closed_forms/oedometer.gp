set terminal pngcairo size 960,600 noenhanced font ',11'
set output 'oedometer.png'
set datafile separator ','
set title 'oedometer at rest: stresses through the depth (one column of particles) (dp = 0.050000000000000003 m, 1280 particles)'
set xlabel 'z [m]'
set ylabel 'stress [Pa]'
set grid
set key outside right top
plot 'oedometer_profile.csv' skip 1 using 1:3 with points lw 2 title 'sigma_zz (SPH)', \
     'oedometer_profile.csv' skip 1 using 1:4 with lines lw 2 title '-rho g (H - z)', \
     'oedometer_profile.csv' skip 1 using 1:2 with points lw 2 title 'sigma_xx (SPH)', \
     'oedometer_profile.csv' skip 1 using 1:5 with lines lw 2 title 'K0 (-rho g (H - z))'
