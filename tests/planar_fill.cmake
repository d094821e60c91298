# The planar residual and Newton fill (engine/planar/planar_fill.c) on a dense
# pattern: the residual against its formula from the rows, every Newton value
# against central differences (rows on, each row off in turn), and two threads
# against one bit for bit.
ks_test_program(test_planar_fill ${KANESIM_TEST_DIR}/test_planar_fill.c)
foreach(case residual newton threads)
  add_test(NAME planar_fill.${case} COMMAND test_planar_fill ${case} ${KANESIM_TEST_DIR}/scenes ${KANESIM_SCENE_DIR})
  set_tests_properties(planar_fill.${case} PROPERTIES LABELS unit WORKING_DIRECTORY ${CMAKE_BINARY_DIR})
endforeach()
