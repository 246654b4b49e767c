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
set label 'no run reaches these depths' at graph 0.5, 0.5 center
plot [0:1][0:1] NaN notitle
