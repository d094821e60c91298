# Scene messages a user can act on: did-you-mean for unknown keys, a UTF-8 BOM skipped.
add_test(NAME scene_hints COMMAND sh ${KANESIM_TEST_DIR}/test_scene_hints.sh ${KANESIM_CLI}
                                     ${CMAKE_CURRENT_BINARY_DIR}/scene_hints)
set_tests_properties(scene_hints PROPERTIES LABELS scene)
