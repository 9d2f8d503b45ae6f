set terminal pngcairo size 960,600 noenhanced font ',11'
set output 'throughput.png'
set datafile separator ','
set title 'dam break: fluid particle-steps per second (median of 3 runs)'
set xlabel 'fluid particles'
set ylabel 'fluid particle-steps / s'
set grid
set key outside right top
set logscale x
set format x '%g'
set yrange [0:*]
plot 'throughput.csv' skip 1 using 2:3 with linespoints pt 6 lw 2 title 'sphfdem, 1 thread', \
     'throughput.csv' skip 1 using 2:4 with linespoints pt 2 lw 2 title 'sphfdem, 2 threads'
