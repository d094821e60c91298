# The output sink (kanesim/sink.h): lines written and read back, write errors.
ks_test_program(test_sink ${KANESIM_TEST_DIR}/test_sink.c)
add_test(NAME sink COMMAND test_sink ${CMAKE_CURRENT_BINARY_DIR})
set_tests_properties(sink PROPERTIES LABELS unit)
