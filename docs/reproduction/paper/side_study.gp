# gnuplot script written by impactdem reproduce; run: gnuplot side_study.gp
set terminal pngcairo size 1300,560 enhanced font ',11'
set output 'side_study.png'
set datafile separator ','
models = 'slab sphere'
ds = '10 20'
sel(m, k, col) = (strcol(1) eq word(models, m) && abs($2 - word(ds, k)) < 1e-6 * $2) ? column(col) : NaN
set multiplot layout 1,2 title "Side study, rho = rho_g: slab masses (open) and sphere masses (filled)" noenhanced
set logscale xy
set grid
set key top left box opaque
set ylabel '{/Symbol d}/d'
set xlabel 'H/d (fig. 2)'
plot for [m=1:2] for [k=1:words(ds)] 'side_study.csv' every ::1 using (sel(m, k, 4)):5 with points pt (m == 1 ? 6 : 7) ps 1.5 lc k title sprintf('%s, d = %s mm', word(models, m), word(ds, k)), \
     x with lines dt 2 lc rgb 'gray40' title '{/Symbol d} = H'
set xlabel 'h/d (= (v_i/V)^2/2 at rho = rho_g)'
set key bottom right
plot for [m=1:2] for [k=1:words(ds)] 'side_study.csv' every ::1 using (sel(m, k, 3)):5 with points pt (m == 1 ? 6 : 7) ps 1.5 lc k notitle, \
     for [m=1:2] for [k=1:words(ds)] 'side_study.csv' every ::1 using (sel(m, k, 3)):6 with points pt 2 ps 1.2 lc k title (m == 1 && k == 1 ? "eq. (2.1) at the model's density ratio per unit area" : '')
unset multiplot
