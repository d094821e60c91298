# Conditioning of the joint path's loop-closure rows (engine/joint/joint_rank.c):
# rho of the ordered LDL^T against Gram-Schmidt and the closed form sin^2 of a
# row's angle to the rows before it, dependent rows, scale, and the weight rule.
ks_test_program(test_joint_rank ${KANESIM_TEST_DIR}/test_joint_rank.c)
foreach(case gram angle weight)
  add_test(NAME joint_rank.${case} COMMAND test_joint_rank ${case})
  set_tests_properties(joint_rank.${case} PROPERTIES LABELS unit)
endforeach()
