# gnuplot script written by impactdem analyze; run: gnuplot fig6.gp
set terminal pngcairo size 900,650 enhanced font ',11'
set output 'fig6.png'
set datafile separator ','
set datafile missing 'nan'
set title "" noenhanced
set key top left box opaque
set grid
set terminal pngcairo size 1200,550 enhanced font ',11'
set output 'fig6.png'
set multiplot layout 1,2
set title 'Fig. 6a: no group with a force fit'
set label 1 'no data' at graph 0.5, 0.5 center
plot [0:1][0:1] NaN notitle
unset label 1
set title 'Fig. 6b: F_z/m against {/Symbol r}_g g z/({/Symbol r} d), all groups' enhanced
set xlabel '{/Symbol r}_g g z/({/Symbol r} d) (m s^{-2})'
set ylabel 'F_z/m (m s^{-2})'
set xrange [0:*]
set yrange [0:*]
set cblabel '{/Symbol r}/{/Symbol r}_g'
set palette rgb 33,13,10
set label 1 'no data' at graph 0.5, 0.5 center
plot [0:1][0:1] NaN notitle
unset label 1
unset multiplot
