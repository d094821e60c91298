# Numeric sanity of scenes (lib/src/scene_check.c) and the assembly report of
# scenes without loop closures (issue 13): tests/test_scene_sanity.c, and the
# CLI's lines for them.
ks_test_program(test_scene_sanity ${KANESIM_TEST_DIR}/test_scene_sanity.c)
add_test(NAME scene_sanity.loopless COMMAND test_scene_sanity loopless ${KANESIM_SCENE_DIR})
foreach(case bad warnings compiled)
  add_test(NAME scene_sanity.${case} COMMAND test_scene_sanity ${case})
endforeach()
set_tests_properties(scene_sanity.loopless scene_sanity.bad scene_sanity.warnings scene_sanity.compiled
  PROPERTIES LABELS unit)

# `kanesim check` on the double pendulum with pin2's u0 = 1e300: exit 1 and one
# line on stderr, the error naming joints[1].u0 (no loop-closure warning); with
# u0 = 1e6 (legal): exit 0 and nothing on stderr.
add_test(NAME scene_sanity.cli_u0
  COMMAND sh -c "set -e
    sed 's/\"q0\": 0.5, \"u0\": 0}/\"q0\": 0.5, \"u0\": 1e300}/' \"$1/double_pendulum.json\" > u0_1e300.json
    sed 's/\"q0\": 0.5, \"u0\": 0}/\"q0\": 0.5, \"u0\": 1e6}/' \"$1/double_pendulum.json\" > u0_1e6.json
    grep -q '1e300' u0_1e300.json && grep -q '1e6' u0_1e6.json
    st=0; \"$0\" check u0_1e300.json > /dev/null 2> u0_1e300.err || st=$?
    cat u0_1e300.err
    test $st -eq 1 && test $(wc -l < u0_1e300.err) -eq 1
    grep -q '^error: u0_1e300.json:12:109: joints\\[1\\].u0: joint .pin2. (revolute): rate 1e+300 rad/s' u0_1e300.err
    ! grep -q 'loop closures' u0_1e300.err
    \"$0\" check u0_1e6.json > /dev/null 2> u0_1e6.err
    cat u0_1e6.err
    test ! -s u0_1e6.err"
    ${KANESIM_CLI} ${KANESIM_SCENE_DIR}
  WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
set_tests_properties(scene_sanity.cli_u0 PROPERTIES LABELS unit)

# Every generator's scene is checked without a line on stderr (sizes where
# `check` is quick; the largest sizes: test_scene_sanity compiled for the chain).
add_test(NAME scene_sanity.cli_gen
  COMMAND sh -c "set -e
    for g in 'chain --n 3000' 'tree --depth 6 --branching 4' 'ladder --n 300' 'fourbars --n 300' 'rope --n 300'; do
      \"$0\" gen $g > gen.json
      \"$0\" check gen.json > /dev/null 2> gen.err
      if test -s gen.err; then echo \"gen $g:\"; cat gen.err; exit 1; fi
    done"
    ${KANESIM_CLI}
  WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
set_tests_properties(scene_sanity.cli_gen PROPERTIES LABELS unit)
