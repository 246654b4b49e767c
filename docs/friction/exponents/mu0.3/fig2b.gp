# gnuplot script written by impactdem analyze; run: gnuplot fig2b.gp
set terminal pngcairo size 900,650 enhanced font ',11'
set output 'fig2b.png'
set datafile separator ','
set datafile missing 'nan'
set title "Fig. 2b: delta/d over A' (rho/rho_g)^beta' (H/d)^alpha', against d/d_g" noenhanced
set key top left box opaque
set grid
set logscale xy
set xlabel 'd/d_g'
set ylabel '({/Symbol d}/d) / [A'' ({/Symbol r}/{/Symbol r}_g)^{{/Symbol b}''} (H/d)^{{/Symbol a}''}]'
set cblabel '{/Symbol r}/{/Symbol r}_g'
set palette rgb 33,13,10
set cbrange [0.5:6]
set xrange [13.3333:60]
set yrange [1.13514:2.0904]
set xtics (4, 6, 8, 10, 15, 20, 30, 40, 60, 80, 100, 150)
set ytics 1.1 format '%.2f'
f(x) = x**0.145564438
plot 'fig2b.csv' every ::1 using 1:3:2 with points pt 7 ps 1.3 lc palette title 'DEM', \
     f(x) with lines dt 2 lw 2 lc rgb 'black' title sprintf('(d/d_g)^{/Symbol k}, {/Symbol k} = %.3f +- %.3f', 0.145564438, 0.0253577298), \
     1.61311571 with lines lw 1 lc rgb 'gray' title 'no d dependence (eq. 2.1)'
