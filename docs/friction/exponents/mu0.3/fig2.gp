# gnuplot script written by impactdem analyze; run: gnuplot fig2.gp
set terminal pngcairo size 900,650 enhanced font ',11'
set output 'fig2.png'
set datafile separator ','
set datafile missing 'nan'
set title "Fig. 2: delta/d against H/d, rho = rho_g" noenhanced
set key top left box opaque
set grid
set logscale xy
set xlabel 'H/d'
set ylabel '{/Symbol d}/d'
set cblabel 'd/d_g'
set palette rgb 33,13,10
set cbrange [20:40]
f(x) = 0.495954195 * x**0.373274361
plot 'fig2.csv' every ::1 using 3:4:2 with points pt 7 ps 1.3 lc palette title 'DEM', \
     f(x) with lines dt 2 lw 2 lc rgb 'black' title sprintf('fit: {/Symbol a} = %.3f', 0.373274361)
