# Log-log error against wall time of one work-precision case (bench/run_precision.sh).
# Variables: case, dmax, djoint (files "wall_s error rtol"), hasmax, hasjoint (0/1:
# the file has points), failed (text: runs that failed or declined, "" for none), out (PNG).
set terminal pngcairo size 800,560 font ",11"
set output out
set logscale xy
set format x "10^{%T}"
set format y "10^{%T}"
set xlabel "wall time of the simulation (s, median)"
set ylabel "error against the reference"
set title sprintf("work-precision: %s (rtol 1e-3 .. 1e-11, atol = rtol/100)", case)
set grid
set key bottom left
set tmargin 5
if (strlen(failed) > 0) set label 2 failed at screen 0.5, 0.96 center font ",9" tc rgb "red"
if (hasmax && hasjoint) {
  plot dmax using 1:2 with linespoints pt 7 title "maximal", \
       '' using 1:2:3 with labels offset 2.5,0.6 font ",8" notitle, \
       djoint using 1:2 with linespoints pt 5 title "joint", \
       '' using 1:2:3 with labels offset -2.5,-0.6 font ",8" notitle
} else { if (!hasmax && !hasjoint) {
  set label 1 "no successful run" at graph 0.5, 0.5 center
  set xrange [1e-4:1]
  set yrange [1e-12:1]
  plot NaN notitle
} else { if (hasmax) {
  plot dmax using 1:2 with linespoints pt 7 title "maximal (joint path declines)", \
       '' using 1:2:3 with labels offset 2.5,0.6 font ",8" notitle
} else {
  plot djoint using 1:2 with linespoints pt 5 title "joint", \
       '' using 1:2:3 with labels offset 2.5,0.6 font ",8" notitle
} } }
