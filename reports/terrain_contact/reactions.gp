set terminal pngcairo size 960,600 noenhanced font ',11'
set output 'reactions.png'
set datafile separator ','
set title 'the ground''s reactions over their analytic values'
set xlabel 'time [s]'
set ylabel 'reaction / analytic [1]'
set grid
set key outside right top
set yrange [0.8:1.2]
plot 'slope_10deg.csv' skip 1 using 1:5 with lines lw 2 title '10 deg normal / W cos, height field', \
     'slope_10deg.csv' skip 1 using 1:6 with lines lw 2 title '10 deg normal / W cos, STL', \
     'slope_10deg.csv' skip 1 using 1:7 with lines lw 2 title '10 deg friction / W sin, height field', \
     'slope_10deg.csv' skip 1 using 1:8 with lines lw 2 title '10 deg friction / W sin, STL', \
     'slope_35deg.csv' skip 1 using 1:5 with lines lw 2 title '35 deg normal / W cos, height field', \
     'slope_35deg.csv' skip 1 using 1:6 with lines lw 2 title '35 deg normal / W cos, STL', \
     'slope_35deg.csv' skip 1 using 1:7 with lines lw 2 title '35 deg friction / mu W cos, height field', \
     'slope_35deg.csv' skip 1 using 1:8 with lines lw 2 title '35 deg friction / mu W cos, STL'
