# Output columns (sim/output.c): ks_sim_column_index against ks_sim_column_name.
ks_test_program(test_output ${KANESIM_TEST_DIR}/test_output.c)
add_test(NAME output.columns COMMAND test_output ${KANESIM_SCENE_DIR})
set_tests_properties(output.columns PROPERTIES LABELS unit)
