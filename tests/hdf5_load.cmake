# HDF5 opened at run time (lib/src/base/hdf5_load.c, the loader of the sink, kanesim view and
# sweep): one table for concurrent first calls, every symbol taken; a file that is no library
# and a library without HDF5's symbols standing as its soname give their statuses.
ks_test_program(test_hdf5_load ${KANESIM_TEST_DIR}/test_hdf5_load.c)
target_include_directories(test_hdf5_load PRIVATE ${HDF5_INCLUDE_DIRS})
add_test(NAME hdf5_load.loaded COMMAND test_hdf5_load loaded)
add_test(NAME hdf5_load.missing COMMAND test_hdf5_load missing ${CMAKE_CURRENT_BINARY_DIR}/hdf5_load)
set_tests_properties(hdf5_load.loaded hdf5_load.missing PROPERTIES LABELS unit)
