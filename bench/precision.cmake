# Work-precision sweep on both formulations, rtol 1e-3 .. 1e-11 (issue #5):
#   bench/run_precision.sh          (table bench/results/precision.md, plots bench/results/precision_*.png)
ks_bench_program(bench_precision ${CMAKE_CURRENT_SOURCE_DIR}/bench_precision.c)
