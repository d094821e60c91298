# kanesim run's output formats and column options (tests/test_cli_outputs.sh):
# HDF5 by extension read with h5dump, a SIGINT'd HDF5 run, --poses / --energy.
foreach(case hdf5 interrupt columns)
  add_test(NAME cli_outputs.${case}
    COMMAND sh ${KANESIM_TEST_DIR}/test_cli_outputs.sh ${KANESIM_CLI} ${KANESIM_SCENE_DIR}
            ${CMAKE_CURRENT_BINARY_DIR}/cli_outputs_${case} ${case})
  set_tests_properties(cli_outputs.${case} PROPERTIES LABELS scene SKIP_RETURN_CODE 77)
endforeach()
