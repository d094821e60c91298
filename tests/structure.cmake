# The compile's structural record (model/structure.c) and the formulation
# choice made from it (sim/formulation.c) on generated scenes with known
# closure rows, planes and crossovers.
ks_test_program(test_structure ${KANESIM_TEST_DIR}/test_structure.c)
add_test(NAME structure.record COMMAND test_structure)
set_tests_properties(structure.record PROPERTIES LABELS unit)
