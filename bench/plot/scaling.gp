# Log-log plot of bench/results/scaling.dat (written by bench/run_scaling.sh):
# CPU time per step against bodies, and memory per body; run in bench/results.
set terminal pngcairo size 1200,500 font ",10"
set output "scaling.png"
set multiplot layout 1,2 title "kanesim scaling (bench/run_scaling.sh; maximal: auto ordering, 1 thread)"
set logscale xy
set grid
set key top left
set xlabel "bodies"
set ylabel "CPU s per step"
nser = 6
# the dashed line: linear cost through the chain's N = 1000 point
f(x) = x * 4e-5
plot for [i=0:nser-1] "scaling.dat" index i using 2:3 with linespoints lw 2 title columnheader(1), \
     f(x) with lines dt 2 lc "gray" title "linear"
set ylabel "peak memory per body (KB)"
set key top right
plot for [i=0:nser-1] "scaling.dat" index i using 2:5 with linespoints lw 2 title columnheader(1), \
     20 with lines dt 2 lc "red" title "20 KB target (rope, 10^5)"
unset multiplot
