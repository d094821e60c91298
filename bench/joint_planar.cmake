# Cost per evaluation of the joint path's planar recursions against the 3-D
# ones (issue 16 item 3): residual, explicit right-hand side and their
# difference (factor + solve) on gen chain and gen tree, the knob
# KS_JOINT_PLANAR switching them (results: bench/results/planar_recursions.md).
ks_bench_program(bench_joint_planar ${CMAKE_CURRENT_SOURCE_DIR}/bench_joint_planar.c)
