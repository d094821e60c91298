# IDA's Newton iteration with our convergence test (newton_convergence.c):
# the test function on scalar corrections against the rule worked out by
# hand (ss after a refresh, the floor on the first iteration, the rate of
# later ones, divergence, the absolute floor's weights), and a scalar DAE run.
ks_test_program(test_newton_convergence ${KANESIM_TEST_DIR}/test_newton_convergence.c)
add_test(NAME newton_convergence.rule COMMAND test_newton_convergence)
set_tests_properties(newton_convergence.rule PROPERTIES LABELS unit)
