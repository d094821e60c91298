# The explicit integrator on the joint path (issue 16): ERK against BDF on the
# app scenes and generators, energy, loop-closure violations after projection,
# the auto choice, failure lines and max_steps (test_erk_driver.c); the CLI's
# --integrator, stat.integrator= and check's integrator lines (test_erk_cli.sh).
ks_test_program(test_erk_driver ${KANESIM_TEST_DIR}/test_erk_driver.c)
foreach(case compare energy loops merson)
  add_test(NAME erk_driver.${case} COMMAND test_erk_driver ${case} ${KANESIM_SCENE_DIR})
  set_tests_properties(erk_driver.${case} PROPERTIES LABELS scene)
endforeach()
foreach(case auto failure)
  add_test(NAME erk_driver.${case} COMMAND test_erk_driver ${case} ${KANESIM_SCENE_DIR})
  set_tests_properties(erk_driver.${case} PROPERTIES LABELS unit)
endforeach()
add_test(NAME erk_driver.cli COMMAND sh ${KANESIM_TEST_DIR}/test_erk_cli.sh ${KANESIM_CLI} ${KANESIM_SCENE_DIR})
set_tests_properties(erk_driver.cli PROPERTIES LABELS unit)
