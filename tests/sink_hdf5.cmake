# The HDF5 sink read back through HDF5: rows bit for bit, attributes,
# filters, a file left by SIGKILL, a file-size limit, size against CSV.
ks_test_program(test_sink_hdf5 ${KANESIM_TEST_DIR}/test_sink_hdf5.c)
target_link_libraries(test_sink_hdf5 PRIVATE PkgConfig::HDF5)
add_test(NAME sink.hdf5 COMMAND test_sink_hdf5 ${KANESIM_SCENE_DIR} ${CMAKE_CURRENT_BINARY_DIR})
set_tests_properties(sink.hdf5 PROPERTIES LABELS unit)
