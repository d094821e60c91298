# The loop blocks' rank monitor (rank_monitor.c): a parallelogram four-bar
# swept through its singular configuration on the dense and the Gram path,
# against ordered Gram-Schmidt and the tau_off / tau_on hysteresis rule.
ks_test_program(test_rank_monitor ${KANESIM_TEST_DIR}/test_rank_monitor.c)
add_test(NAME rank_monitor.singular COMMAND test_rank_monitor)
set_tests_properties(rank_monitor.singular PROPERTIES LABELS unit)
