# The joint-coordinate recursions (joint_tree.c) against independent answers:
# M from inverse-dynamics columns (symmetric, positive definite, ½ uᵀ M u =
# kinetic energy), articulated-body solves and forward dynamics against dense
# LU, the energy rate along the motion, twists against differences of poses,
# and a pendulum's closed form.
ks_test_program(test_joint_tree ${KANESIM_TEST_DIR}/test_joint_tree.c)
add_test(NAME joint_tree.recursions COMMAND test_joint_tree)
set_tests_properties(joint_tree.recursions PROPERTIES LABELS unit)
