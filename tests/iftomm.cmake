# The IFToMM / Test-Set benchmark scenes (apps/scenes/iftomm_*.json, sources in
# apps/scenes/README.md): published reference values, exact solutions and
# invariants. 'andrews': the Test Set's seven angles at t = 0.03 to 7 digits at
# rtol 1e-10 (registered once the multiplier tolerances were fixed, issue #5).
ks_test_program(test_iftomm ${KANESIM_TEST_DIR}/test_iftomm.c)
foreach(case pendulum andrews_start andrews bricard)
  add_test(NAME iftomm.${case} COMMAND test_iftomm ${KANESIM_SCENE_DIR} ${case})
  set_tests_properties(iftomm.${case} PROPERTIES LABELS scene)
endforeach()
foreach(case pendulum_long flyball fourbars)
  add_test(NAME iftomm.${case} COMMAND test_iftomm ${KANESIM_SCENE_DIR} ${case})
  set_tests_properties(iftomm.${case} PROPERTIES LABELS "scene;slow")
endforeach()
add_test(NAME iftomm.check
  COMMAND sh ${KANESIM_TEST_DIR}/test_iftomm.sh ${KANESIM_CLI} ${KANESIM_SCENE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/iftomm_check)
set_tests_properties(iftomm.check PROPERTIES LABELS scene)
