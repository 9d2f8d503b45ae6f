set terminal pngcairo size 960,600 noenhanced font ',11'
set output 'deposit.png'
set datafile separator ','
set title 'G62 stand-in: final deposit thickness (cells >= 0.5 m) over 10 m contours (dp = 2.4 m)'
set xlabel 'x [m]'
set ylabel 'y [m]'
set grid
set key outside right top
set size ratio -1
set cblabel 'thickness [m]'
set palette rgb 33,13,10
plot 'contours.csv' skip 1 using 1:2 with dots lc 'gray50' lw 2 notitle, \
     'deposit.csv' skip 1 using 1:2:3 with points pt 5 ps 0.6 palette lw 2 notitle
