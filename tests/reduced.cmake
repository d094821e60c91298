# The reduced formulation (issue 15): the joint engine with the loop closures
# eliminated, against the joint path's dense closure solves and known answers.
ks_test_program(test_reduced ${KANESIM_TEST_DIR}/test_reduced.c)
foreach(case paths rhombic fourbars)
  add_test(NAME reduced.${case} COMMAND test_reduced ${case} ${KANESIM_SCENE_DIR})
  set_tests_properties(reduced.${case} PROPERTIES LABELS scene)
endforeach()
