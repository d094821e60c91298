# Reliability of the CLI's output (tests/test_cli_io.sh): write errors on a full
# disk or device, unopenable outputs, unrepresentable row counts, killed runs.
foreach(case open_error write_errors full_disk row_count killed)
  add_test(NAME cli_io.${case}
    COMMAND sh ${KANESIM_TEST_DIR}/test_cli_io.sh ${KANESIM_CLI} ${KANESIM_SCENE_DIR}
            ${CMAKE_CURRENT_BINARY_DIR}/cli_io_${case} ${case})
  set_tests_properties(cli_io.${case} PROPERTIES LABELS scene)
endforeach()
