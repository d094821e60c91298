# Planar mode of the maximal path (issue #4): detection on every scene and
# generator, the rhombic linkage against eq. (83), trajectories and loads
# against the 3-D path, energy on a chain, the Newton matrix against finite
# differences, the switches (no_planar, joint formulation), and one thread
# against two above the parallel size (residual and Newton fill on threads).
ks_test_program(test_planar ${KANESIM_TEST_DIR}/test_planar.c)
foreach(case detect rhombic compare energy jacobian switch)
  add_test(NAME planar.${case} COMMAND test_planar ${case} ${KANESIM_SCENE_DIR})
  set_tests_properties(planar.${case} PROPERTIES LABELS unit)
endforeach()
add_test(NAME planar.threads COMMAND test_planar threads ${KANESIM_SCENE_DIR})
set_tests_properties(planar.threads PROPERTIES LABELS scene)
# The CLI: check prints planar=1 for the rhombic linkage, planar=0 with its
# reason for the rope; run --stats reports planar mode on the maximal path and
# not with --no-planar.
add_test(NAME planar.cli_check
  COMMAND sh -c "\"$0\" check \"$1/rhombic_linkage.json\" | grep -qx 'planar=1' && \"$0\" gen rope --n 3 > rope3.json && \"$0\" check rope3.json | grep -qx 'planar=0' && \"$0\" check rope3.json | grep -q '^planar_reason=joint .* is spherical$'"
          ${KANESIM_CLI} ${KANESIM_SCENE_DIR})
add_test(NAME planar.cli_run
  COMMAND sh -c "\"$0\" run \"$1/four_bar.json\" --formulation maximal --t-end 0.1 --stats -o /dev/null 2>&1 | grep -qx 'stat.planar=1' && \"$0\" run \"$1/four_bar.json\" --formulation maximal --no-planar --t-end 0.1 --stats -o /dev/null 2>&1 | grep -qx 'stat.planar=0'"
          ${KANESIM_CLI} ${KANESIM_SCENE_DIR})
set_tests_properties(planar.cli_check planar.cli_run PROPERTIES LABELS unit WORKING_DIRECTORY ${CMAKE_BINARY_DIR})
