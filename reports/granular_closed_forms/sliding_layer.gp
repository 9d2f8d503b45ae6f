set terminal pngcairo size 960,600 noenhanced font ',11'
set output 'sliding_layer.png'
set datafile separator ','
set title 'a layer sliding over rough beds: its mean velocity against the closed forms'
set xlabel 't [s]'
set ylabel 'mean velocity [m/s]'
set grid
set key outside right top
set key inside top right
set yrange [0:1.05]
plot 'sliding_velocity.csv' skip 1 using 1:2 with lines lw 2 title 'closed form, 3 alpha_phi g', \
     'sliding_velocity.csv' skip 1 using 1:3 with lines lw 2 title 'closed form, mu g (mu = 0.2)', \
     'sliding_velocity.csv' skip 1 using 1:4 with points lw 2 title 'no-slip, alpha = 0.1, 10 rows', \
     'sliding_velocity.csv' skip 1 using 1:5 with points lw 2 title 'no-slip, alpha = 0.1, 20 rows', \
     'sliding_velocity.csv' skip 1 using 1:6 with points lw 2 title 'Coulomb mu = 0.2, alpha = 0.1, 10 rows', \
     'sliding_velocity.csv' skip 1 using 1:7 with points lw 2 title 'Coulomb mu = 1, alpha = 0.1, 10 rows', \
     'sliding_velocity.csv' skip 1 using 1:8 with points lw 2 title 'no-slip, alpha = 1, 10 rows', \
     'sliding_velocity.csv' skip 1 using 1:9 with points lw 2 title 'no-slip, alpha = 1, 20 rows'
