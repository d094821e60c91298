# Command-line behaviour of check and run (CONTRACT.md): keys, columns, rows,
# assembly report, failure and interruption handling, bad input, out of memory.
foreach(case check_rhombic run_default run_csv inconsistent_start failure_keeps_rows interrupt formulation bad_input
             out_of_memory)
  add_test(NAME cli.${case}
    COMMAND sh ${KANESIM_TEST_DIR}/test_cli.sh ${KANESIM_CLI} ${KANESIM_SCENE_DIR}
            ${CMAKE_CURRENT_BINARY_DIR}/cli_${case} ${case})
  set_tests_properties(cli.${case} PROPERTIES LABELS scene SKIP_RETURN_CODE 77)
endforeach()
