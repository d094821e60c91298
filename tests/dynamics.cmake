# Dynamics of the maximal-coordinate path: the paper's rhombic linkage, energy
# and constraint conservation, analytic Jacobians against finite differences,
# the Newton-matrix pattern, and joint loads against Newton-Euler.
ks_test_program(test_rhombic ${KANESIM_TEST_DIR}/test_rhombic.c)
foreach(case table1 exact reactions)
  add_test(NAME rhombic.${case} COMMAND test_rhombic ${KANESIM_SCENE_DIR} ${case})
  set_tests_properties(rhombic.${case} PROPERTIES LABELS scene)
endforeach()

ks_test_program(test_jacobians ${KANESIM_TEST_DIR}/test_jacobians.c)
add_test(NAME jacobians.rows COMMAND test_jacobians rows)
add_test(NAME jacobians.newton COMMAND test_jacobians newton ${KANESIM_SCENE_DIR})
set_tests_properties(jacobians.rows jacobians.newton PROPERTIES LABELS unit)

ks_test_program(test_conservation ${KANESIM_TEST_DIR}/test_conservation.c)
add_test(NAME conservation.energy COMMAND test_conservation energy ${KANESIM_SCENE_DIR})
add_test(NAME conservation.balance COMMAND test_conservation balance ${KANESIM_SCENE_DIR})
set_tests_properties(conservation.energy conservation.balance PROPERTIES LABELS scene)

ks_test_program(test_topology ${KANESIM_TEST_DIR}/test_topology.c)
add_test(NAME topology COMMAND test_topology)
set_tests_properties(topology PROPERTIES LABELS unit)

ks_test_program(test_block_rank ${KANESIM_TEST_DIR}/test_block_rank.c)
add_test(NAME block_rank COMMAND test_block_rank ${KANESIM_SCENE_DIR})
set_tests_properties(block_rank PROPERTIES LABELS unit)
ks_test_program(test_rank_gram ${KANESIM_TEST_DIR}/test_rank_gram.c)
add_test(NAME rank_gram COMMAND test_rank_gram)
set_tests_properties(rank_gram PROPERTIES LABELS unit)
