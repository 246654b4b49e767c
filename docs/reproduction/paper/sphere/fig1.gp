# gnuplot script written by impactdem analyze; run: gnuplot fig1.gp
set terminal pngcairo size 900,650 enhanced font ',11'
set output 'fig1.png'
set datafile separator ','
set datafile missing 'nan'
set title "Fig. 1: no run with a readable series" noenhanced
set key top left box opaque
set grid
set xlabel 't (ms)'
set ylabel 'z (mm)'
set key bottom right
set label 'no data' at graph 0.5, 0.5 center
plot [0:1][0:1] NaN notitle
