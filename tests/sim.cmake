# The simulation facade: advance's time checks on both integrators.
ks_test_program(test_sim ${KANESIM_TEST_DIR}/test_sim.c)
add_test(NAME sim.advance COMMAND test_sim ${KANESIM_SCENE_DIR})
set_tests_properties(sim.advance PROPERTIES LABELS unit)
