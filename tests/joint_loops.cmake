# Loop closures on the joint-coordinate path (issue #6 phase 2): the rhombic
# linkage against eq. (83), Andrews' squeezer against the Test Set, every loop
# scene and generator against the maximal path (trajectories, accelerations,
# determinate loads), finite-difference checks of the closure blocks, and IDA's
# counters with the O(N) Newton matrix against the exact one.
ks_test_program(test_joint_loops ${KANESIM_TEST_DIR}/test_joint_loops.c)
foreach(case rhombic andrews compare scenes jacobian newton)
  add_test(NAME joint_loops.${case} COMMAND test_joint_loops ${case} ${KANESIM_SCENE_DIR})
  set_tests_properties(joint_loops.${case} PROPERTIES LABELS scene)
endforeach()
