set terminal pngcairo size 960,600 noenhanced font ',11'
set output 'energy_budget.png'
set datafile separator ','
set title 'energy budget of the coupled run'
set xlabel 'time [s]'
set ylabel 'energy [J]'
set grid
set key outside right top
plot 'wall.csv' skip 1 using 1:7 with lines lw 2 title 'potential energy change', \
     'wall.csv' skip 1 using 1:6 with lines lw 2 title 'kinetic', \
     'wall.csv' skip 1 using 1:8 with lines lw 2 title 'EOS internal', \
     'wall.csv' skip 1 using 1:9 with lines lw 2 title 'artificial viscosity dissipation', \
     'wall.csv' skip 1 using 1:10 with lines lw 2 title 'density diffusion work', \
     'wall.csv' skip 1 using 1:11 with lines lw 2 title 'blocks: kinetic + strain', \
     'wall.csv' skip 1 using 1:12 with lines lw 2 title 'imbalance'
