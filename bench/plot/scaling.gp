# Log-log plots of bench/results/scaling.dat (written by bench/run_scaling.sh),
# run in bench/results: CPU time per step against bodies, the same per body
# (flat = linear scaling), and peak memory per body.
set terminal pngcairo size 1650,520 font ",10" noenhanced
set output "scaling.png"
set multiplot layout 1,3 title "kanesim scaling: gen chain | ladder | fourbars | rope (bench/run_scaling.sh; maximal path: auto ordering, 1 thread; CPU time of 30 steps after 10)"
set logscale x
set grid
set xlabel "bodies"
set format y "%g"
nser = 6
set logscale y
set key top left
set ylabel "CPU s per step"
# the dashed line: cost proportional to bodies through the chain's N = 1000 point
f(x) = x * 2e-5
plot for [i=0:nser-1] "scaling.dat" index i using 2:3 with linespoints lw 2 title columnheader(1), \
     f(x) with lines dt 2 lc "gray" title "proportional to bodies"
set ylabel "CPU microseconds per step per body"
set key bottom right
plot for [i=0:nser-1] "scaling.dat" index i using 2:4 with linespoints lw 2 title columnheader(1)
set ylabel "peak memory per body (KB, whole process)"
set key top right
plot for [i=0:nser-1] "scaling.dat" index i using 2:5 with linespoints lw 2 title columnheader(1), \
     20 with lines dt 2 lc "red" title "20 KB target (rope at 10^5)"
unset multiplot
