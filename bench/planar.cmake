# Planar mode against the 3-D maximal path (issue #4): time per step on gen
# chain / ladder; peak memory per mode under /usr/bin/time -v (bench_planar --mode).
ks_bench_program(bench_planar ${CMAKE_CURRENT_SOURCE_DIR}/bench_planar.c)
