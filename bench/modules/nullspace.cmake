# Complements side by side (issue #5): PUTD (seed, stable) against the zero-eigenvalue
# theorem, SVD, LU coordinate partitioning and LAPACK QR, on scene loop blocks and
# random matrices, and the simulated error of the rhombic linkage with each:
#   bench/run_nullspace.sh          (bench/results/nullspace.md)
ks_module_study(bench_nullspace ${CMAKE_CURRENT_LIST_DIR}/bench_nullspace.c)
target_link_libraries(bench_nullspace PRIVATE ${LAPACK_LIBRARIES})
