# IDA's step floor follows the time reached (issue 13, defect 4): the double
# pendulum to t = 60 s with an end time of 1e9 s on the joint, planar and 3-D paths.
ks_test_program(test_step_floor ${KANESIM_TEST_DIR}/test_step_floor.c)
add_test(NAME step_floor COMMAND test_step_floor ${KANESIM_SCENE_DIR})
set_tests_properties(step_floor PROPERTIES LABELS scene)
