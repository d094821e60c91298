# Scene errors with the line and column of the offending value (issue 19 item 2):
# the locator on hand-counted texts (scene/json_locate.c), and `check`'s one
# error line for files, standard input, CRLF, a byte-order mark, escaped and
# unicode keys, a missing key and the numeric range checks.
ks_test_program(test_json_locate ${KANESIM_TEST_DIR}/test_json_locate.c)
add_test(NAME scene_errors.locate COMMAND test_json_locate)
set_tests_properties(scene_errors.locate PROPERTIES LABELS unit)
add_test(NAME scene_errors.check
  COMMAND sh ${KANESIM_TEST_DIR}/test_scene_errors.sh ${KANESIM_CLI} ${CMAKE_CURRENT_BINARY_DIR}/scene_errors)
set_tests_properties(scene_errors.check PROPERTIES LABELS unit)
# The loader's JSON parser (scene/json_dom.c) accepts what jansson accepts and builds the same tree.
ks_test_program(test_json_dom ${KANESIM_TEST_DIR}/test_json_dom.c)
foreach(case edges mutations)
  add_test(NAME scene_errors.json_${case} COMMAND test_json_dom ${case} ${KANESIM_SCENE_DIR})
  set_tests_properties(scene_errors.json_${case} PROPERTIES LABELS unit)
endforeach()
