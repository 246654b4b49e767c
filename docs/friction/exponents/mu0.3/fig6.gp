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
set title 'Fig. 6a: F_z/m against z (d = 20 mm, {/Symbol r}/{/Symbol r}_g = 2)' enhanced
set xlabel 'z (mm)'
set ylabel 'F_z/m (m s^{-2})'
set xrange [0:*]
set yrange [0:*]
plot 'fig6.csv' every ::1 using (($1 == 6) ? $5*1e3 : NaN):(($1 == 6) ? $7 : NaN):8 with yerrorbars pt 7 title 'DEM', 0.882721161 * x with lines dt 2 lw 2 title 'a_z {/Symbol r}_g g z/({/Symbol r} d), a_z = 3.6'
set title 'Fig. 6b: F_z/m against {/Symbol r}_g g z/({/Symbol r} d), all groups' enhanced
set xlabel '{/Symbol r}_g g z/({/Symbol r} d) (m s^{-2})'
set ylabel 'F_z/m (m s^{-2})'
set xrange [0:*]
set yrange [0:*]
set cblabel '{/Symbol r}/{/Symbol r}_g'
set palette rgb 33,13,10
plot 'fig6.csv' every ::1 using 9:7:8 with yerrorbars pt 7 lc rgb '#3060c0' title 'DEM', 3.60294351 * x with lines dt 2 lw 2 lc rgb 'black' title 'fit a_z = 3.6', x with lines dt 3 lw 2 lc rgb 'red' title 'paper a_z = 1'
unset multiplot
