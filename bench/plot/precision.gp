# Log-log work-precision plot of one case (bench/run_precision.sh): error against
# CPU time (left) and against residual / right-hand-side evaluations (right), one
# curve per formulation + integrator.
# Variables: case; dir (a folder of files, one per series, named FORMULATION+INTEGRATOR,
# lines "cpu_s error rtol_exponent res_evals"); series (the names of the files with
# points, space-separated, "" for none); failed (text: runs that failed or declined,
# "" for none); out (PNG).
set terminal pngcairo size 1300,580 font ",11"
set output out
set logscale xy
set format x "10^{%T}"
set format y "10^{%T}"
set grid
set key bottom left font ",10"
set tmargin 5
n = words(series)
label(s) = system("echo ".s." | sed 's/+/ + /'")
set label 3 sprintf("work-precision: %s (rtol 1e-3 .. 1e-11, atol = rtol/100; point labels: -log10 rtol)", case) \
  at screen 0.5, 0.975 center font ",12"
if (strlen(failed) > 0) set label 2 failed at screen 0.5, 0.935 center font ",9" tc rgb "red"
set multiplot layout 1, 2
if (n == 0) {
  set label 1 "no successful run" at graph 0.5, 0.5 center
  set xrange [1e-4:1]
  set yrange [1e-12:1]
  plot NaN notitle
  unset label 1
  plot NaN notitle
} else {
  set xlabel "CPU time of the simulation (s, median of repeats)"
  set ylabel "error against the reference"
  plot for [i=1:n] dir."/".word(series, i) using 1:2 with linespoints pt (4 + i) lw 1.5 title label(word(series, i)), \
       for [i=1:n] dir."/".word(series, i) using 1:2:3 with labels offset char 1.2, char (0.5 - 0.3 * i) \
         font ",7" tc lt i notitle
  unset label 2
  unset label 3
  set xlabel "residual (bdf) or right-hand-side (erk) evaluations"
  plot for [i=1:n] dir."/".word(series, i) using 4:2 with linespoints pt (4 + i) lw 1.5 title label(word(series, i)), \
       for [i=1:n] dir."/".word(series, i) using 4:2:3 with labels offset char 1.2, char (0.5 - 0.3 * i) \
         font ",7" tc lt i notitle
}
unset multiplot
