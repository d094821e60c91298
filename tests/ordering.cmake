# KLU orderings (metis | amd | colamd | natural): names, the permutation
# convention of KLU's user-ordering hook, and on Newton-matrix patterns of
# chains and the rhombic linkage the same solution for every ordering; the
# KLU solver's choice between keeping a refactorisation and factoring afresh.
ks_test_program(test_ordering ${KANESIM_TEST_DIR}/test_ordering.c)
add_test(NAME ordering.parse COMMAND test_ordering parse)
add_test(NAME ordering.grid COMMAND test_ordering grid)
add_test(NAME ordering.chain COMMAND test_ordering chain)
add_test(NAME ordering.rhombic COMMAND test_ordering rhombic ${KANESIM_SCENE_DIR})
add_test(NAME ordering.refactor COMMAND test_ordering refactor)
set_tests_properties(ordering.parse ordering.grid ordering.chain ordering.rhombic ordering.refactor PROPERTIES LABELS unit)
