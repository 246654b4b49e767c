# gnuplot script written by impactdem analyze; run: gnuplot fig5_paper.gp
set terminal pngcairo size 900,650 enhanced font ',11'
set output 'fig5_paper.png'
set datafile separator ','
set datafile missing 'nan'
set title "" noenhanced
set key top left box opaque
set grid
set terminal pngcairo size 1500,500 enhanced font ',11'
set output 'fig5_paper.png'
set multiplot layout 1,3
set offsets 0, graph 0.08, graph 0.08, 0
set title 'Fig. 5a (paper protocol): d_1 against z, d = 20 mm, {/Symbol r} = {/Symbol r}_g' enhanced
set xlabel 'z (mm)'
set ylabel 'd_1 (mm)'
set xrange [25:55]
set yrange [0:*]
set label 1 'no data' at graph 0.5, 0.5 center
plot [0:1][0:1] NaN notitle
unset label 1
set title 'Fig. 5b (paper protocol): d_1 against d, {/Symbol r} = {/Symbol r}_g, z = 20 mm' enhanced
set xlabel 'd (mm)'
set ylabel 'd_1 (mm)'
set xrange [0:*]
set yrange [0:*]
set label 1 'no data' at graph 0.5, 0.5 center
plot [0:1][0:1] NaN notitle
unset label 1
set title 'Fig. 5c (paper protocol): d_1/d against {/Symbol r}/{/Symbol r}_g, d = 20 mm, z = 30 mm' enhanced
set xlabel '{/Symbol r}/{/Symbol r}_g'
set ylabel 'd_1/d'
set xrange [0:*]
set yrange [0:*]
set label 1 'no data' at graph 0.5, 0.5 center
plot [0:1][0:1] NaN notitle
unset label 1
unset multiplot
