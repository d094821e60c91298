# The joint-coordinate engine (issue #6) against the maximal one: gen chains,
# the double pendulum, a 3-D spherical chain, a branched tree, every joint type,
# reversed joints and a floating body, torques and springs; energy; the Newton
# approximation against the exact matrix; one and two threads (threads);
# particles rejected (loops: joint_loops.cmake).
ks_test_program(test_joint_engine ${KANESIM_TEST_DIR}/test_joint_engine.c)
foreach(case chain double_pendulum spherical tree types reversed forces energy newton loops scenes threads)
  add_test(NAME joint_engine.${case} COMMAND test_joint_engine ${case} ${KANESIM_SCENE_DIR})
  set_tests_properties(joint_engine.${case} PROPERTIES LABELS scene)
endforeach()
