# gnuplot script written by impactdem analyze; run: gnuplot fig4_paper.gp
set terminal pngcairo size 900,650 enhanced font ',11'
set output 'fig4_paper.png'
set datafile separator ','
set datafile missing 'nan'
set title "Fig. 4 by the paper's protocol: d = 20 mm, rho = rho_g, at z = 30, 40, 50 mm (d_1 = 36.4 mm in the paper)" noenhanced
set key top left box opaque
set grid
set xlabel 'v^2 (m^2 s^{-2})'
set ylabel '-dv/dt + g (m s^{-2})'
plot 'fig4_paper.csv' every ::1 using (((abs($1 - 0.02) < 1e-8 && abs($2 - 1) < 1e-6) && abs($3 - 0.03) < 1e-9) ? $4 : NaN):5 with points pt 10 ps 1.4 lc 3 title 'z = 30 mm', \
     14.5425397 + x / 0.0344995972 with lines dt 2 lw 2 lc 3 title 'd_1 = 34.5 mm', \
     'fig4_paper.csv' every ::1 using (((abs($1 - 0.02) < 1e-8 && abs($2 - 1) < 1e-6) && abs($3 - 0.04) < 1e-9) ? $4 : NaN):5 with points pt 12 ps 1.4 lc 4 title 'z = 40 mm', \
     14.7342022 + x / 0.0284376274 with lines dt 2 lw 2 lc 4 title 'd_1 = 28.4 mm', \
     'fig4_paper.csv' every ::1 using (((abs($1 - 0.02) < 1e-8 && abs($2 - 1) < 1e-6) && abs($3 - 0.05) < 1e-9) ? $4 : NaN):5 with points pt 14 ps 1.4 lc 5 title 'z = 50 mm', \
     18.4248595 + x / 0.0287895142 with lines dt 2 lw 2 lc 5 title 'd_1 = 28.8 mm'
