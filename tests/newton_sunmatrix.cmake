# The Newton matrix as IDA's SUNMatrix: pattern copied once, zero keeps it.
ks_test_program(test_newton_sunmatrix ${KANESIM_TEST_DIR}/test_newton_sunmatrix.c)
add_test(NAME newton_sunmatrix.pattern COMMAND test_newton_sunmatrix)
set_tests_properties(newton_sunmatrix.pattern PROPERTIES LABELS unit)
