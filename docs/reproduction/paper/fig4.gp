# gnuplot script written by impactdem analyze; run: gnuplot fig4.gp
set terminal pngcairo size 900,650 enhanced font ',11'
set output 'fig4.png'
set datafile separator ','
set datafile missing 'nan'
set title "Fig. 4: reduced acceleration -dv/dt + g = f_y/m, d = 20 mm, rho/rho_g = 0.5" noenhanced
set key top left box opaque
set grid
set xlabel 'v^2 (m^2 s^{-2})'
set ylabel '-dv/dt + g (m s^{-2})'
set label 'no data' at graph 0.5, 0.5 center
plot [0:1][0:1] NaN notitle
