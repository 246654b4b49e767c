# gnuplot script written by impactdem analyze; run: gnuplot fig5.gp
set terminal pngcairo size 900,650 enhanced font ',11'
set output 'fig5.png'
set datafile separator ','
set datafile missing 'nan'
set title "" noenhanced
set key top left box opaque
set grid
set terminal pngcairo size 1500,500 enhanced font ',11'
set output 'fig5.png'
set multiplot layout 1,3
set title 'Fig. 5a: d_1 against z (d = 20 mm, {/Symbol r}/{/Symbol r}_g = 2)' enhanced
set xlabel 'z (mm)'
set ylabel 'd_1 (mm)'
plot 'fig5.csv' every ::1 using (($1 == 6) ? $5*1e3 : NaN):(($1 == 6) ? $7*1e3 : NaN):($8*1e3) with yerrorbars pt 7 title 'DEM', 32.4582639 with lines dt 2 lw 2 title 'mean d_1 = 32.5 mm'
set title 'Fig. 5b: d_1 against d at {/Symbol r} = {/Symbol r}_g (group means)' enhanced
set xlabel 'd (mm)'
set ylabel 'd_1 (mm)'
set xrange [0:*]
set yrange [0:*]
set label 1 'no data' at graph 0.5, 0.5 center
plot [0:1][0:1] NaN notitle
unset label 1
set title 'Fig. 5c: d_1/d against {/Symbol r}/{/Symbol r}_g (group means)' enhanced
set xlabel '{/Symbol r}/{/Symbol r}_g'
set ylabel 'd_1/d'
plot 'fig5_groups.csv' every ::1 using 3:4:5 with yerrorbars pt 7 title 'DEM', 0.815891209 * x with lines dt 2 lw 2 title 'd_1/d = 0.816 {/Symbol r}/{/Symbol r}_g'
unset multiplot
