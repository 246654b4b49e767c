# gnuplot script written by impactdem analyze; run: gnuplot fig7.gp
set terminal pngcairo size 900,650 enhanced font ',11'
set output 'fig7.png'
set datafile separator ','
set datafile missing 'nan'
set title "Fig. 7: stopping time master curve" noenhanced
set key top left box opaque
set grid
set xlabel 'v_i/V'
set ylabel 't_s/{/Symbol t}_z'
set key bottom left
set yrange [0:*]
set cblabel '{/Symbol r}/{/Symbol r}_g'
set logscale cb
set palette rgb 33,13,10
set multiplot
set cbrange [0.5:6]
set arrow 1 from 2, graph 0 to 2, graph 1 nohead dt 3 lc rgb 'gray40'
plot 'fig7.csv' every ::1 using 1:2:4 with points pt 7 ps 1.2 lc palette title 'DEM, t_s', \
     'fig7_model.csv' every ::1 using 1:2 with lines lw 2 lc rgb 'black' title 'eq. (4.2), a_z = 1, a_v = 0.8', \
     'fig7.csv' every ::1 using 1:7:4 with points pt 6 ps 1.2 lc palette title 'DEM, t_{99} (depth at 0.99 {/Symbol d})', \
     'fig7_model.csv' every ::1 using 1:4 with lines dt 3 lw 2 lc rgb 'black' title 'eq. (4.2), a_z = 1, a_v = 0.8: t_{99}', \
     'fig7_model.csv' every ::1 using 1:3 with lines dt 2 lw 2 lc rgb 'red' title sprintf('eq. (4.2), fitted a_z = %.3g, a_v = %.3g', 3.60294351, 1.15959508), \
     (x > 2 ? 1.30422182 : NaN) with lines dt 4 lw 2 lc rgb 'gray30' title sprintf('plateau %.3f', 1.30422182), \
     (x >= 2.35946942 ? 1.3164899 : 1.3164899 * (x / 2.35946942)**-0.262727475) with lines dt 1 lw 1 lc rgb 'gray50' title sprintf('hinge fit to t_s: plateau from v_i/V = %.2g', 2.35946942)
unset arrow 1
unset title
set origin 0.45, 0.42
set size 0.42, 0.36
set xlabel 'v_i (m/s)'
set ylabel 't_s (ms)'
unset colorbox
set key off
set yrange [0:*]
set object 1 rectangle from graph 0,0 to graph 1,1 behind fc rgb 'white' fs solid
set offsets graph 0.05, graph 0.08, graph 0.08, 0
plot 'fig7.csv' every ::1 using 5:($6*1e3):4 with points pt 7 ps 0.8 lc palette notitle
unset multiplot
