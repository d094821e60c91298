# Per-step cost of the joint-coordinate engine on gen chain, N = 100 .. 10^4,
# against the maximal engine at equal tolerance (issue #6).
ks_bench_program(bench_joint_chain ${CMAKE_CURRENT_SOURCE_DIR}/bench_joint_chain.c)
# Loop closures on the joint path against the maximal path (issue #6 phase 2):
# rhombic-linkage work-precision (theta error <= 1e-6 over [0, 1] s) and the cost
# against the number of closure rows (gen fourbars / ladder, --scale).
ks_bench_program(bench_joint_loops ${CMAKE_CURRENT_SOURCE_DIR}/bench_joint_loops.c)
