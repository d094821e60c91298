# The planar acceleration-level / projection system (engine/planar/planar_kkt.c):
# random solves against the dense matrix at round-off (loop rows off in turn),
# the velocity projection onto the planar and the 3-D rows, and the
# accelerations against the 3-D maximal path's at the same state.
ks_test_program(test_planar_kkt ${KANESIM_TEST_DIR}/test_planar_kkt.c)
foreach(case solve accel)
  add_test(NAME planar_kkt.${case} COMMAND test_planar_kkt ${case} ${KANESIM_TEST_DIR}/scenes ${KANESIM_SCENE_DIR})
  set_tests_properties(planar_kkt.${case} PROPERTIES LABELS unit)
endforeach()
