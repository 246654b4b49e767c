# gnuplot script written by impactdem analyze; run: gnuplot fig6_paper.gp
set terminal pngcairo size 900,650 enhanced font ',11'
set output 'fig6_paper.png'
set datafile separator ','
set datafile missing 'nan'
set title "" noenhanced
set key top left box opaque
set grid
set terminal pngcairo size 1500,500 enhanced font ',11'
set output 'fig6_paper.png'
set multiplot layout 1,3
set offsets 0, graph 0.08, graph 0.08, 0
set title 'Fig. 6a (paper protocol): F_z/m against z, d = 20 mm, {/Symbol r} = {/Symbol r}_g' enhanced
set xlabel 'z (mm)'
set ylabel 'F_z/m (m s^{-2})'
set xrange [0:55]
set yrange [0:*]
set label 1 'no data' at graph 0.5, 0.5 center
plot [0:1][0:1] NaN notitle
unset label 1
set title 'Fig. 6b (paper protocol): F_z/m against 1/d, {/Symbol r} = {/Symbol r}_g, z = 20 mm' enhanced
set xlabel '1/d (m^{-1})'
set ylabel 'F_z/m (m s^{-2})'
set xrange [0:*]
set yrange [0:*]
set label 1 'no data' at graph 0.5, 0.5 center
plot [0:1][0:1] NaN notitle
unset label 1
set title 'Fig. 6c (paper protocol): F_z/(m g) against {/Symbol r}_g/{/Symbol r}, d = 20 mm, z = 30 mm' enhanced
set xlabel '{/Symbol r}_g/{/Symbol r}'
set ylabel 'F_z/(m g)'
set xrange [0:*]
set yrange [0:*]
set label 1 'no data' at graph 0.5, 0.5 center
plot [0:1][0:1] NaN notitle
unset label 1
unset multiplot
