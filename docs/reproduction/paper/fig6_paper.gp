# gnuplot script written by impactdem analyze; run: gnuplot fig6_paper.gp
set terminal pngcairo size 900,650 enhanced font ',11'
set output 'fig6_paper.png'
set datafile separator ','
set datafile missing 'nan'
set title "" noenhanced
set key top left box opaque
set grid
set terminal pngcairo size 1500,500 enhanced font ',11'
set output 'fig6_paper.png'
set multiplot layout 1,3
set offsets 0, graph 0.08, graph 0.08, 0
set title 'Fig. 6a (paper protocol): F_z/m against z, d = 20 mm, {/Symbol r} = {/Symbol r}_g' enhanced
set xlabel 'z (mm)'
set ylabel 'F_z/m (m s^{-2})'
set xrange [0:55]
set yrange [0:*]
plot 'fig56_paper_lines.csv' every ::1 using ((abs($1 - 0.02) < 1e-8 && abs($2 - 1) < 1e-6) ? $3*1e3 : NaN):6:7 with yerrorbars pt 7 title 'DEM', 27.0401351 + -0.242135723 * x with lines dt 2 lw 2 title 'free line, a_z = -0.494', 0.458904816 * x with lines dt 1 lw 1 title 'through 0, a_z = 0.937', 0.49 * x with lines dt 3 lw 2 lc rgb 'red' title 'paper a_z = 1'
set title 'Fig. 6b (paper protocol): F_z/m against 1/d, {/Symbol r} = {/Symbol r}_g, z = 20 mm' enhanced
set xlabel '1/d (m^{-1})'
set ylabel 'F_z/m (m s^{-2})'
set xrange [0:*]
set yrange [0:*]
plot 'fig56_paper_lines.csv' every ::1 using ((abs($2 - 1) < 1e-6 && abs($3 - 0.02) < 1e-9) ? 1/$1 : NaN):6:7 with yerrorbars pt 7 title 'DEM', 0.490169679 * x with lines dt 2 lw 2 title 'a_z = 2.5', 0.196 * x with lines dt 3 lw 2 lc rgb 'red' title 'paper a_z = 1'
set title 'Fig. 6c (paper protocol): F_z/(m g) against {/Symbol r}_g/{/Symbol r}, d = 20 mm, z = 30 mm' enhanced
set xlabel '{/Symbol r}_g/{/Symbol r}'
set ylabel 'F_z/(m g)'
set xrange [0:*]
set yrange [0:*]
plot 'fig56_paper_lines.csv' every ::1 using ((abs($1 - 0.02) < 1e-8 && abs($3 - 0.03) < 1e-9) ? 1/$2 : NaN):($6/9.8):($7/9.8) with yerrorbars pt 7 title 'DEM', 1.82748008 * x with lines dt 2 lw 2 title 'a_z = 1.22', 1.5 * x with lines dt 3 lw 2 lc rgb 'red' title 'paper a_z = 1'
unset multiplot
