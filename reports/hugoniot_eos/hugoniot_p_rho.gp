set terminal pngcairo size 960,600 noenhanced font ',11'
set output 'hugoniot_p_rho.png'
set datafile separator ','
set title 'Us-Up EOS on the Hugoniot: water, c0 = 1480 m/s, s = 1.79'
set xlabel 'density rho [kg/m^3]'
set ylabel 'pressure p [Pa]'
set grid
set key outside right top
plot 'hugoniot_exact.csv' skip 1 using 2:3 with lines lw 2 title 'analytic rho0 Us Up', \
     'hugoniot.csv' skip 1 using 2:4 with points pt 6 ps 1.6 lw 2 title 'EOS, Gamma0 = 0', \
     'hugoniot.csv' skip 1 using 2:5 with points pt 2 ps 1.2 lw 2 title 'EOS, Gamma0 = 0.5', \
     'hugoniot.csv' skip 1 using 2:6 with points pt 1 ps 1.2 lw 2 title 'EOS, Gamma0 = 2'
