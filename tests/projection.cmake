# Projection onto the enforced rows (model/projection.c): lands on every row
# (dependent ones too) in position and velocity, is idempotent, takes the
# minimum velocity change in its metric, and works with a loop row off.
ks_test_program(test_projection ${KANESIM_TEST_DIR}/test_projection.c)
foreach(case manifold idempotent metric rows_off roundoff)
  add_test(NAME projection.${case} COMMAND test_projection ${case} ${KANESIM_SCENE_DIR})
  set_tests_properties(projection.${case} PROPERTIES LABELS unit)
endforeach()
