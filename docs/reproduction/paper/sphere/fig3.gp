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
set label 'no data' at graph 0.5, 0.5 center
plot [0.1:10][0.1:10] NaN notitle
