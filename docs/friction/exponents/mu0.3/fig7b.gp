# gnuplot script written by impactdem analyze; run: gnuplot fig7b.gp
set terminal pngcairo size 900,650 enhanced font ',11'
set output 'fig7b.png'
set datafile separator ','
set datafile missing 'nan'
set title "Fig. 7b: depth over rho d/rho_g against v_i/V, with eq. (4.2)" noenhanced
set key top left box opaque
set grid
set xlabel 'v_i/V'
set ylabel '{/Symbol d} {/Symbol r}_g/({/Symbol r} d)'
set yrange [0:*]
set key bottom right
set cblabel '{/Symbol r}/{/Symbol r}_g'
set logscale cb
set palette rgb 33,13,10
set cbrange [0.5:6]
plot 'fig7b_model.csv' every ::1 using 1:2 with lines lw 2 lc rgb 'black' title 'eq. (4.2), a_z = 1, a_v = 0.8 (paper)', \
     'fig7b_model.csv' every ::1 using 1:3 with lines dt 2 lw 2 lc rgb 'red' title sprintf('eq. (4.2), from the forces: a_z = %.3g, a_v = %.3g', 3.60294351, 1.15959508), \
     'fig7b_model.csv' every ::1 using 1:4 with lines dt 4 lw 2 lc rgb 'blue' title sprintf('eq. (4.2), fitted to the depths: a_z = %.3g, a_v = %.3g', 6.94589653, 0.543293487), \
     'fig7b.csv' every ::1 using 1:2:4 with points pt 7 ps 1.2 lc palette title 'DEM'
