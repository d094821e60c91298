# IDA's error weights (lib/src/error_weights.c) against hand-worked values:
# the multipliers' h / h_lam scaling, the accuracy floor and its steps, the
# step floor, the λ / μ tolerance factors of a ks_tuning.
ks_test_program(test_error_weights ${KANESIM_TEST_DIR}/test_error_weights.c)
add_test(NAME error_weights.values COMMAND test_error_weights)
set_tests_properties(error_weights.values PROPERTIES LABELS unit)
