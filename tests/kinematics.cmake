# Maximal-coordinate kinematics (kinematics.c): body points, twists, joint
# frames, joint coordinates, rates and accelerations of every joint type
# against finite differences of positions along a motion.
ks_test_program(test_kinematics ${KANESIM_TEST_DIR}/test_kinematics.c)
add_test(NAME kinematics.motion COMMAND test_kinematics)
set_tests_properties(kinematics.motion PROPERTIES LABELS unit)
