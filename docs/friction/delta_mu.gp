# gnuplot script written by impactdem reproduce; run: gnuplot delta_mu.gp
set terminal pngcairo size 1500,900
set output 'delta_mu.png'
set datafile separator ','
set multiplot layout 2,3
set xlabel '{/Symbol m}'
set grid
set key top right
set offsets graph 0.05, graph 0.05, graph 0.1, graph 0.1
cases = 'fig1 heavy light'
kinds = 'frictional frictionless'
sel(k, b, col) = (strcol(1) eq word(cases, k) && strcol(2) eq word(kinds, b)) ? column(col) : NaN
set ylabel '{/Symbol d}/d'
plot for [k=1:words(cases)] for [b=1:2] 'delta_mu.csv' every ::1 using (sel(k, b, 3)):5:6 with yerrorlines title word(cases, k).', '.word(kinds, b).' beds'
set ylabel 't_s (ms)'
plot for [k=1:words(cases)] for [b=1:2] 'delta_mu.csv' every ::1 using (sel(k, b, 3)):(1e3*$17):(1e3*$18) with yerrorlines title word(cases, k).', '.word(kinds, b).' beds, first stop', \
     for [k=1:words(cases)] for [b=1:2] 'delta_mu.csv' every ::1 using (sel(k, b, 3)):(1e3*$7) with points pt 6 lc 'black' notitle
set ylabel 'rise / {/Symbol d}'
plot for [k=1:words(cases)] for [b=1:2] 'delta_mu.csv' every ::1 using (sel(k, b, 3)):9:10 with yerrorlines title word(cases, k).', '.word(kinds, b).' beds'
set ylabel 'a_z of the run''s own law (F_z)'
plot for [k=1:words(cases)] for [b=1:2] 'delta_mu.csv' every ::1 using (sel(k, b, 3)):11:12 with yerrorlines title word(cases, k).', '.word(kinds, b).' beds'
set ylabel 'a_v of the run''s own law (F_v)'
plot for [k=1:words(cases)] for [b=1:2] 'delta_mu.csv' every ::1 using (sel(k, b, 3)):13:14 with yerrorlines title word(cases, k).', '.word(kinds, b).' beds'
unset multiplot
