# The elimination width of the spanning tree and the tree chosen by it
# (model/tree_width.c, model/topology.c): generated ladders take the comb,
# fourbars and every repository scene keep the breadth-first tree, the 8-row
# threshold; both width algorithms agree (also on random graphs), and the
# trees equal references built from their description.
ks_test_program(test_tree_width ${KANESIM_TEST_DIR}/test_tree_width.c)
foreach(case generated threshold random scenes)
  add_test(NAME tree_width.${case} COMMAND test_tree_width ${case} ${KANESIM_SCENE_DIR} ${KANESIM_TEST_DIR}/scenes)
  set_tests_properties(tree_width.${case} PROPERTIES LABELS unit)
endforeach()
