# gnuplot script written by impactdem analyze; run: gnuplot fig4.gp
set terminal pngcairo size 900,650 enhanced font ',11'
set output 'fig4.png'
set datafile separator ','
set datafile missing 'nan'
set title "Fig. 4: reduced acceleration -dv/dt + g = f_y/m, d = 20 mm, rho/rho_g = 2" noenhanced
set key top left box opaque
set grid
set xlabel 'v^2 (m^2 s^{-2})'
set ylabel '-dv/dt + g (m s^{-2})'
plot 'fig4.csv' every ::1 using (($1 == 6 && $4 == 0) ? $6 : NaN):(($1 == 6 && $4 == 0) ? $7 : NaN) with points pt 6 ps 1.4 lc 1 title 'z = 20 mm', \
     22.3903321 + x * 30.8087951 with lines dt 2 lw 2 lc 1 title 'F_z/m + v^2/d_1, d_1 = 32.5 mm', \
     'fig4.csv' every ::1 using (($1 == 6 && $4 == 1) ? $6 : NaN):(($1 == 6 && $4 == 1) ? $7 : NaN) with points pt 8 ps 1.4 lc 2 title 'z = 30 mm', \
     'fig4.csv' every ::1 using (($1 == 6 && $4 == 2) ? $6 : NaN):(($1 == 6 && $4 == 2) ? $7 : NaN) with points pt 10 ps 1.4 lc 3 title 'z = 40 mm'
