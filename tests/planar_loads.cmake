# Joint loads of flat planar scenes from the in-plane multipliers
# (engine/planar/planar_loads.c): every body's Newton-Euler balance with the
# 3-D path's accelerations and applied forces, and the flatness decision.
ks_test_program(test_planar_loads ${KANESIM_TEST_DIR}/test_planar_loads.c)
foreach(case balance flat)
  add_test(NAME planar_loads.${case} COMMAND test_planar_loads ${case} ${KANESIM_TEST_DIR}/scenes ${KANESIM_SCENE_DIR})
  set_tests_properties(planar_loads.${case} PROPERTIES LABELS unit)
endforeach()
