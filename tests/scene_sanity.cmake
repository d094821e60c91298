# Numeric sanity of scenes (lib/src/scene_check.c, issue 13):
# tests/test_scene_sanity.c, and `kanesim check` on the generators' scenes.
ks_test_program(test_scene_sanity ${KANESIM_TEST_DIR}/test_scene_sanity.c)
foreach(case bad warnings compiled)
  add_test(NAME scene_sanity.${case} COMMAND test_scene_sanity ${case})
endforeach()
set_tests_properties(scene_sanity.bad scene_sanity.warnings scene_sanity.compiled PROPERTIES LABELS unit)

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
