# z(t) of the paper's fig. 1 case (d = 30 mm, rho = rho_g, v_i = 1 m/s) from
# the series of the runs (gnuplot docs/fig1/zt.gp, from the repo root, with
# the run folders fig1_x0.5 and fig1_x0.45 in the current directory).
set terminal pngcairo size 900,600
set output 'docs/fig1/zt.png'
set datafile separator ','
set xlabel 't (ms)'
set ylabel 'z (mm)'
set grid
set yrange [0:42]
set key bottom right
set title 'Fig. 1 case: d = 30 d_g, {/Symbol r} = {/Symbol r}_g, v_i = 1 m/s, 30 035 grains (slab masses)'
set arrow from graph 0, first 39 to graph 1, first 39 nohead dt 2 lc rgb 'gray40'
set label 'eq. (2.1): {/Symbol d} = 39 mm' at graph 0.02, first 40 tc rgb 'gray40'
plot 'fig1_x0.5/series.csv' every ::1 using ($1*1e3):($2*1e3) with lines lw 2 title 'x_0 = 0.50 W', \
     'fig1_x0.45/series.csv' every ::1 using ($1*1e3):($2*1e3) with lines lw 2 title 'x_0 = 0.45 W'
