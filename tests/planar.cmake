# Planar mode of the maximal path (issue #4): detection on every scene and
# generator, the rhombic linkage against eq. (83), trajectories and loads
# against the 3-D path, energy on a chain, the Newton matrix against finite
# differences, and the switches (no_planar, joint formulation).
ks_test_program(test_planar ${KANESIM_TEST_DIR}/test_planar.c)
foreach(case detect rhombic compare energy jacobian switch)
  add_test(NAME planar.${case} COMMAND test_planar ${case} ${KANESIM_SCENE_DIR})
  set_tests_properties(planar.${case} PROPERTIES LABELS unit)
endforeach()
