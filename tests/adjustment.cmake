# The assembly's adjustment report (model/adjustment.c): the joint, coordinate,
# unit and amount of the largest q and u change, against closed-form geometry.
ks_test_program(test_adjustment ${KANESIM_TEST_DIR}/test_adjustment.c)
foreach(case crank velocity slider quaternion)
  add_test(NAME adjustment.${case} COMMAND test_adjustment ${case} ${KANESIM_SCENE_DIR})
  set_tests_properties(adjustment.${case} PROPERTIES LABELS unit)
endforeach()
