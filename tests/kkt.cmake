# The maximal coordinates' saddle-point system (model/kkt.c): random solves
# against the dense matrix from the model's arrays (mass and metric weights,
# refactorisation, rows switched off) at round-off, and a hinged rod at rest
# against its closed-form accelerations and hinge load.
ks_test_program(test_kkt ${KANESIM_TEST_DIR}/test_kkt.c)
foreach(case solve rows_off rod)
  add_test(NAME kkt.${case} COMMAND test_kkt ${case} ${KANESIM_SCENE_DIR})
  set_tests_properties(kkt.${case} PROPERTIES LABELS unit)
endforeach()
