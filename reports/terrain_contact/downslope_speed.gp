set terminal pngcairo size 960,600 noenhanced font ',11'
set output 'downslope_speed.png'
set datafile separator ','
set title 'downslope speed of the block''s centre of mass'
set xlabel 'time [s]'
set ylabel 'speed [m/s]'
set grid
set key outside right top
plot 'slope_10deg.csv' skip 1 using 1:2 with lines lw 2 title '10 deg, height field', \
     'slope_10deg.csv' skip 1 using 1:3 with lines lw 2 title '10 deg, STL', \
     'slope_35deg.csv' skip 1 using 1:2 with lines lw 2 title '35 deg, height field', \
     'slope_35deg.csv' skip 1 using 1:3 with lines lw 2 title '35 deg, STL', \
     'slope_35deg.csv' skip 1 using 1:4 with lines lw 2 title '35 deg: g (sin - mu cos) t'
