# The consistent initial state (model/assembly.c): closure rows at q0 / v0 on
# every app scene and generator, tree scenes reading back their q0 / u0, the
# adjustment report, and the mobility / redundancy of known mechanisms.
ks_test_program(test_assembly ${KANESIM_TEST_DIR}/test_assembly.c)
foreach(case closure tree adjust ranks)
  add_test(NAME assembly.${case} COMMAND test_assembly ${case} ${KANESIM_SCENE_DIR})
  set_tests_properties(assembly.${case} PROPERTIES LABELS unit)
endforeach()
