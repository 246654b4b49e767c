# gnuplot script written by impactdem analyze; run: gnuplot fig5_paper.gp
set terminal pngcairo size 900,650 enhanced font ',11'
set output 'fig5_paper.png'
set datafile separator ','
set datafile missing 'nan'
set title "" noenhanced
set key top left box opaque
set grid
set terminal pngcairo size 1500,500 enhanced font ',11'
set output 'fig5_paper.png'
set multiplot layout 1,3
set offsets 0, graph 0.08, graph 0.08, 0
set title 'Fig. 5a (paper protocol): d_1 against z, d = 20 mm, {/Symbol r} = {/Symbol r}_g' enhanced
set xlabel 'z (mm)'
set ylabel 'd_1 (mm)'
set xrange [25:55]
set yrange [0:*]
plot 'fig56_paper_lines.csv' every ::1 using (((abs($1 - 0.02) < 1e-8 && abs($2 - 1) < 1e-6) && $3 > 0.025) ? $3*1e3 : NaN):($8*1e3):($9*1e3) with yerrorbars pt 7 title 'DEM', 30.5755796 with lines dt 2 lw 2 title 'mean 30.6 mm', 36.4 with lines dt 3 lw 2 lc rgb 'red' title 'paper 36.4 mm'
set title 'Fig. 5b (paper protocol): d_1 against d, {/Symbol r} = {/Symbol r}_g, z = 20 mm' enhanced
set xlabel 'd (mm)'
set ylabel 'd_1 (mm)'
set xrange [0:*]
set yrange [0:*]
plot 'fig56_paper_lines.csv' every ::1 using ((abs($2 - 1) < 1e-6 && abs($3 - 0.02) < 1e-9) ? $1*1e3 : NaN):($8*1e3):($9*1e3) with yerrorbars pt 7 title 'DEM', 1.55266823 * x with lines dt 2 lw 2 title 'd_1 = 1.55 d', 1.3 * x with lines dt 3 lw 2 lc rgb 'red' title 'paper 1.3 d'
set title 'Fig. 5c (paper protocol): d_1/d against {/Symbol r}/{/Symbol r}_g, d = 20 mm, z = 30 mm' enhanced
set xlabel '{/Symbol r}/{/Symbol r}_g'
set ylabel 'd_1/d'
set xrange [0:*]
set yrange [0:*]
plot 'fig56_paper_lines.csv' every ::1 using ((abs($1 - 0.02) < 1e-8 && abs($3 - 0.03) < 1e-9) ? $2 : NaN):($8/$1):($9/$1) with yerrorbars pt 7 title 'DEM', 1.07541467 * x with lines dt 2 lw 2 title 'd_1/d = 1.08 {/Symbol r}/{/Symbol r}_g', 1.2 * x with lines dt 3 lw 2 lc rgb 'red' title 'paper 1.2'
unset multiplot
