# gnuplot script written by impactdem analyze; run: gnuplot fig1.gp
set terminal pngcairo size 900,650 enhanced font ',11'
set output 'fig1.png'
set datafile separator ','
set datafile missing 'nan'
set title "Fig. 1: d30_rho1_v1.084_x0.5_s1_mu0.3 (d = 30 mm = 30 d_g, rho/rho_g = 1, v_i = 1.084 m/s)" noenhanced
set key top left box opaque
set grid
set xlabel 't (ms)'
set ylabel 'z (mm)'
set key bottom right
plot 'fig1.csv' every ::1 using ($1*1e3):($2*1e3) with lines lw 2 title 'DEM', \
     '' every ::1 using ($1*1e3):($4*1e3) with lines dt 2 lw 2 title 'eq. (4.2), a_z = 1, a_v = 0.8'
