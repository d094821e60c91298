# The IDA driver (ida_driver.c) on a test engine through engine.h's ops: a
# particle on a circle as a GGL index-2 DAE against its closed form; t_stop,
# statistics, a restart after a rank switch, the failure lines (non-finite
# residual, max_steps, cancel, singular start), an engine with no unknowns.
ks_test_program(test_ida_driver ${KANESIM_TEST_DIR}/test_ida_driver.c)
add_test(NAME ida_driver.circle COMMAND test_ida_driver)
set_tests_properties(ida_driver.circle PROPERTIES LABELS unit)
