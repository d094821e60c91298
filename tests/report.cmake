# The public structure report equals `kanesim check`'s output.
ks_test_program(test_report ${KANESIM_TEST_DIR}/test_report.c)
add_test(NAME report.check COMMAND test_report ${KANESIM_CLI} ${KANESIM_SCENE_DIR} ${CMAKE_CURRENT_BINARY_DIR})
set_tests_properties(report.check PROPERTIES LABELS scene)
