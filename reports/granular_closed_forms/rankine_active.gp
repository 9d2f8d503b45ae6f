set terminal pngcairo size 960,600 noenhanced font ',11'
set output 'rankine_active.png'
set datafile separator ','
set title 'Rankine: the front wall''s force as it moves away, against K_a (smooth box, phi = 30 deg)'
set xlabel 'wall displacement [mm]'
set ylabel 'F / (1/2 gamma H^2 B)'
set grid
set key outside right top
set arrow from graph 0, first 0.33333333333333331 to graph 1, first 0.33333333333333331 nohead dashtype 2 lc rgb 'black'
set label 'K_a' at graph 0.02, first 0.32833333333333331
plot 'rankine_rows10.csv' skip 1 using 2:3 with lines lw 2 title '10 rows', \
     'rankine_rows20.csv' skip 1 using 2:3 with lines lw 2 title '20 rows'
