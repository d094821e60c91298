# The command line as users expect it (tests/test_cli_options.sh, issue 19
# items 1 and 4): help and version, --opt=value, exact option names with
# suggestions, one error line per mistake, stdin scenes, the output never onto
# the scene, warnings, the 1 GB limit and --max-rows, signals, progress lines,
# the table's --dt-out, gen: scenes built in memory, write errors.
foreach(case help version option_forms unknown_options one_error stdin same_file warnings size_limit signals
             progress table_dt_out gen_scenes write_errors full_tmpfs)
  add_test(NAME cli_options.${case}
    COMMAND sh ${KANESIM_TEST_DIR}/test_cli_options.sh ${KANESIM_CLI} ${KANESIM_SCENE_DIR}
            ${CMAKE_CURRENT_BINARY_DIR}/cli_options_${case} ${PROJECT_VERSION} ${case})
  set_tests_properties(cli_options.${case} PROPERTIES LABELS scene SKIP_RETURN_CODE 77)
endforeach()
