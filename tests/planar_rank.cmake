# Loop blocks beside tree branches (issue 13, defect 1): the planar rank
# monitor's row lists, and runs on the planar, 3-D and joint paths against
# the scenes' independent parts run alone.
ks_test_program(test_planar_rank ${KANESIM_TEST_DIR}/test_planar_rank.c)
foreach(case layout run)
  add_test(NAME planar_rank.${case} COMMAND test_planar_rank ${case})
  set_tests_properties(planar_rank.${case} PROPERTIES LABELS unit)
endforeach()
