# The joint tree's planar recursions against its 3-D ones (issue 16 item 3):
# every planar app scene and the generators chain, tree, ladder, fourbars at
# random states (twists, inverse dynamics, M⁻¹ tau, forward dynamics, loads,
# point helpers to round-off), and whole runs, BDF and ERK, against runs with
# KS_JOINT_PLANAR=0 within the integration tolerance.
ks_test_program(test_joint_planar ${KANESIM_TEST_DIR}/test_joint_planar.c)
add_test(NAME joint_planar.recursions COMMAND test_joint_planar recursions ${KANESIM_SCENE_DIR})
set_tests_properties(joint_planar.recursions PROPERTIES LABELS unit)
add_test(NAME joint_planar.runs COMMAND test_joint_planar runs ${KANESIM_SCENE_DIR})
set_tests_properties(joint_planar.runs PROPERTIES LABELS scene)
