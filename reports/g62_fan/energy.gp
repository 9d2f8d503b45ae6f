set terminal pngcairo size 960,600 noenhanced font ',11'
set output 'energy.png'
set datafile separator ','
set title 'G62 stand-in: kinetic energy, viscous dissipation E_V and frictional work E_f (dp = 2.4 m)'
set xlabel 'time [s]'
set ylabel 'energy [J]'
set grid
set key outside right top
plot 'energies.csv' skip 1 using 1:2 with lines lw 2 title 'kinetic', \
     'energies.csv' skip 1 using 1:3 with lines lw 2 title 'E_V', \
     'energies.csv' skip 1 using 1:4 with lines lw 2 title 'E_f'
