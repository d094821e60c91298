# The joint type tables (scene/joint_types.c): rows, rates and coordinates of
# each type against its kinematic pair's degrees of freedom, names, invalid
# types, and one compiled joint of each type (rows, coordinates, mobility).
ks_test_program(test_joint_types ${KANESIM_TEST_DIR}/test_joint_types.c)
foreach(case table model)
  add_test(NAME joint_types.${case} COMMAND test_joint_types ${case})
  set_tests_properties(joint_types.${case} PROPERTIES LABELS unit)
endforeach()
