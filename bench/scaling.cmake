# Cost per step, per Newton-matrix factorisation and per residual against N
# for gen chain | ladder | fourbars | rope, both formulations, each ordering,
# threads 1 and 2 (issue #4): one case per process; the sweep, peak memory,
# table and plot come from bench/run_scaling.sh.
ks_bench_program(bench_scaling ${CMAKE_CURRENT_SOURCE_DIR}/bench_scaling.c)
