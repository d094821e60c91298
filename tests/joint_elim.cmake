# Loop closures eliminated at their lowest common ancestor (issue 15,
# engine/joint/joint_elim.c): x and λ of the acceleration-level KKT system
# against the dense solution on every loop scene and the loop generators.
ks_test_program(test_joint_elim ${KANESIM_TEST_DIR}/test_joint_elim.c)
foreach(case kkt random)
  add_test(NAME joint_elim.${case} COMMAND test_joint_elim ${case} ${KANESIM_SCENE_DIR})
  set_tests_properties(joint_elim.${case} PROPERTIES LABELS unit)
endforeach()
