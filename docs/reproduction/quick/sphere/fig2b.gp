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
set cbrange [0.5:2]
set label 'no data (needs >= 6 runs with delta, H > 0; found 4)' at graph 0.5, 0.5 center
plot [1:100][0.1:10] NaN notitle
