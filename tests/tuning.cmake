# Experiment knobs (lib/src/tuning.c): defaults with no KS_* variable set, and
# each variable's effect on its own field (tuning.h's table).
ks_test_program(test_tuning ${KANESIM_TEST_DIR}/test_tuning.c)
add_test(NAME tuning.env COMMAND test_tuning)
set_tests_properties(tuning.env PROPERTIES LABELS unit)
