# The joint path's Newton solver (joint_linsol.c) inside an IDA run of a
# chain: each solve against a dense solve of the documented recursive matrix
# and of the exact finite-difference Newton matrix (dense mode); the end
# state against Runge-Kutta on the tree's forward dynamics.
ks_test_program(test_joint_linsol ${KANESIM_TEST_DIR}/test_joint_linsol.c)
add_test(NAME joint_linsol.newton COMMAND test_joint_linsol)
set_tests_properties(joint_linsol.newton PROPERTIES LABELS unit)
