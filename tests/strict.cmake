# Scene errors a user can act on (issue 19 item 2): --strict for run and check,
# KS_SCENE_STRICT in the library, and "hold": true in the assembly
# (tests/test_strict.sh from the command line, tests/test_hold.c from the library).
ks_test_program(test_hold ${KANESIM_TEST_DIR}/test_hold.c)
foreach(case hold impossible strict)
  add_test(NAME hold.${case} COMMAND test_hold ${case} ${KANESIM_SCENE_DIR})
  set_tests_properties(hold.${case} PROPERTIES LABELS unit)
endforeach()
foreach(case strict hold)
  add_test(NAME strict.${case}
    COMMAND sh ${KANESIM_TEST_DIR}/test_strict.sh ${KANESIM_CLI} ${KANESIM_SCENE_DIR}
            ${CMAKE_CURRENT_BINARY_DIR}/strict_${case} ${case})
  set_tests_properties(strict.${case} PROPERTIES LABELS scene)
endforeach()
