# The KLU solver's two index widths (lib/src/klu_solver.c): 32-bit KLU by
# default, the 64-bit fallback forced by KS_KLU_INT32_LIMIT; bitwise the same
# solutions, factors and refactorisations, for every ordering.
ks_test_program(test_klu_solver ${KANESIM_TEST_DIR}/test_klu_solver.c)
add_test(NAME klu_solver.widths COMMAND test_klu_solver widths)
set_tests_properties(klu_solver.widths PROPERTIES LABELS unit)
