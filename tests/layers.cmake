# The quoted-include graph of lib/src follows the folder order of
# lib/src/README.md and has no cycle (issue 14).
add_test(NAME layers COMMAND ${CMAKE_COMMAND} -DSRC=${PROJECT_SOURCE_DIR}/lib/src -P ${KANESIM_TEST_DIR}/layers/check_layers.cmake)
set_tests_properties(layers PROPERTIES LABELS unit)
