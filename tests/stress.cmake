# Stress tests (issue #5, "Stress tests"; tests/test_stress.c says what each measures
# and where each bound comes from): redundant constraints, ill-conditioning, a long
# run, PUTD numerics on mechanism matrices, failure modes. Scenes of their own are in
# tests/scenes/stress/. Cases over ~5 s are labelled slow.
ks_test_program(test_stress ${KANESIM_TEST_DIR}/test_stress.c)
set(KANESIM_STRESS_SCENES ${KANESIM_TEST_DIR}/scenes/stress)

# ks_stress_test(CASE LABELS): one ctest entry stress.CASE.
function(ks_stress_test case labels)
  add_test(NAME stress.${case}
    COMMAND test_stress ${case} ${KANESIM_SCENE_DIR} ${KANESIM_STRESS_SCENES} ${KANESIM_CLI}
            ${CMAKE_CURRENT_BINARY_DIR}/stress_${case})
  set_tests_properties(stress.${case} PROPERTIES LABELS "${labels}" TIMEOUT 600)
endfunction()

foreach(case redundant_rhombic redundant_four_bar redundant_bricard redundant_door)
  ks_stress_test(${case} scene)
endforeach()
