# The planar model (engine/planar/planar_rows.c): row gradients and Hessians
# against differences with their masks, rows and rates against the 3-D joint
# frames of the same flat scene, the state maps, and the generalised forces
# against the 3-D ones by virtual power (tests/scenes/planar/all_rows.json:
# every row kind; and the planar app scenes).
ks_test_program(test_planar_rows ${KANESIM_TEST_DIR}/test_planar_rows.c)
foreach(case derivs maximal forces)
  add_test(NAME planar_rows.${case} COMMAND test_planar_rows ${case} ${KANESIM_TEST_DIR}/scenes ${KANESIM_SCENE_DIR})
  set_tests_properties(planar_rows.${case} PROPERTIES LABELS unit)
endforeach()
