# Sparsity patterns (lib/src/sparse.c): the in-place pattern builder against a
# dense reference (duplicates, long and empty columns, lookups, index limits).
ks_test_program(test_sparse ${KANESIM_TEST_DIR}/test_sparse.c)
add_test(NAME sparse.pattern COMMAND test_sparse)
set_tests_properties(sparse.pattern PROPERTIES LABELS unit)
