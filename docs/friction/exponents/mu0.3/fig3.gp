# gnuplot script written by impactdem analyze; run: gnuplot fig3.gp
set terminal pngcairo size 900,650 enhanced font ',11'
set output 'fig3.png'
set datafile separator ','
set datafile missing 'nan'
set title "Fig. 3: (delta/d)(H/d)^-alpha against rho/rho_g" noenhanced
set key top left box opaque
set grid
set logscale xy
set xlabel '{/Symbol r}/{/Symbol r}_g'
set ylabel '({/Symbol d}/d)(H/d)^{-{/Symbol a}}'
set cblabel 'd/d_g'
set palette rgb 33,13,10
set cbrange [20:40]
f(x) = 0.486027065 * x**0.613073419
plot 'fig3.csv' every ::1 using 1:4:3 with points pt 7 ps 1.3 lc palette title 'DEM', \
     f(x) with lines dt 2 lw 2 lc rgb 'black' title sprintf('fit: {/Symbol b} = %.3f', 0.613073419)
