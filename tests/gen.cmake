# Scaling-study generators (`kanesim gen tree|ladder|fourbars|rope`):
# structure and layout of each (test_gen), the CLI's check of each output,
# bad arguments, the help text, and a large-size run (slow).
ks_test_program(test_gen ${KANESIM_TEST_DIR}/test_gen.c)
add_test(NAME gen_scenes COMMAND test_gen)
set_tests_properties(gen_scenes PROPERTIES LABELS unit)

# N = 10^5 (bodies up to 3*10^5) through files: load and counts, compile the
# loop-free ones; prints sizes and times.
add_test(NAME gen_scenes_large COMMAND test_gen --large 100000 ${CMAKE_CURRENT_BINARY_DIR})
set_tests_properties(gen_scenes_large PROPERTIES LABELS slow)

# `kanesim check` on each output: exit 0, nothing on stderr, and the expected
# loop_blocks, redundant and dof lines.
foreach(case
    "tree_3x2|tree --depth 3 --branching 2|7|0|0|7"
    "ladder_3|ladder --n 3|9|1|9|3"
    "fourbars_3|fourbars --n 3|7|1|9|1"
    "rope_3|rope --n 3|3|0|0|9")
  string(REPLACE "|" ";" f "${case}")
  list(GET f 0 name)
  list(GET f 1 args)
  list(GET f 2 bodies)
  list(GET f 3 blocks)
  list(GET f 4 redundant)
  list(GET f 5 dof)
  add_test(NAME "gen_check_${name}"
    COMMAND sh -c "\"$0\" gen ${args} > gen_${name}.json && \"$0\" check gen_${name}.json > gen_${name}.out 2> gen_${name}.err && cat gen_${name}.out gen_${name}.err && test ! -s gen_${name}.err && grep -qx 'bodies=${bodies}' gen_${name}.out && grep -qx 'loop_blocks=${blocks}' gen_${name}.out && grep -qx 'redundant=${redundant}' gen_${name}.out && grep -qx 'dof=${dof}' gen_${name}.out"
            ${KANESIM_CLI}
    WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  set_tests_properties("gen_check_${name}" PROPERTIES LABELS unit)
endforeach()

# Bad arguments fail with exit status 1 and one `error: gen: ...` line on stderr
# (name|arguments|a fragment the message must contain).
foreach(case
    "tree_no_depth|tree --branching 2|needs --depth"
    "tree_no_branching|tree --depth 3|needs --branching"
    "tree_depth_zero|tree --depth 0 --branching 2|--depth must be"
    "tree_branching_word|tree --depth 3 --branching two|--branching must be"
    "tree_depth_no_value|tree --branching 2 --depth|--depth needs a value"
    "tree_too_many|tree --depth 20 --branching 2|more than 1000000 rods"
    "tree_huge|tree --depth 1000000 --branching 1000000|more than 1000000 rods"
    "tree_n|tree --n 3|unknown option"
    "ladder_no_n|ladder|needs --n"
    "ladder_fraction|ladder --n 2.5|--n must be"
    "ladder_empty|ladder --n ''|--n must be"
    "fourbars_zero|fourbars --n 0|--n must be"
    "fourbars_negative|fourbars --n=-3|--n must be"
    "fourbars_unknown|fourbars --n 3 --m 2|unknown option '--m'"
    "rope_too_large|rope --n 1000001|--n must be"
    "rope_no_value|rope --n|--n needs a value"
    "ropeladder_too_large|ropeladder --n 333334|at most 333333 rungs"
    "unknown_generator|grid --n 3|unknown generator 'grid'")
  string(REPLACE "|" ";" f "${case}")
  list(GET f 0 name)
  list(GET f 1 args)
  list(GET f 2 expect)
  add_test(NAME "gen_bad_${name}"
    COMMAND sh -c "err=$(\"$0\" gen ${args} 2>&1 >/dev/null); st=$?; echo \"$err\"; test $st -eq 1 && test $(printf '%s\\n' \"$err\" | wc -l) -eq 1 && printf '%s\\n' \"$err\" | grep -q '^error: gen: ' && printf '%s\\n' \"$err\" | grep -qF -- \"$1\""
            ${KANESIM_CLI} "${expect}")
  set_tests_properties("gen_bad_${name}" PROPERTIES LABELS unit)
endforeach()

# Good spellings: --opt=V and -n as gen chain takes them.
add_test(NAME gen_option_forms
  COMMAND sh -c "\"$0\" gen tree --depth=2 --branching=3 | grep -q '\"name\": \"rod4\"' && \"$0\" gen rope -n 2 | grep -q '\"name\": \"ball2\"' && ! \"$0\" gen rope -n 2 | grep -q 'rod3'"
          ${KANESIM_CLI})
set_tests_properties(gen_option_forms PROPERTIES LABELS unit)

# The help texts name every generator and its options.
add_test(NAME gen_help
  COMMAND sh -c "h=$(\"$0\" gen --help) && u=$(\"$0\" --help) && for g in 'gen tree --depth D --branching B' 'gen ladder --n N' 'gen fourbars --n N' 'gen rope --n N' 'gen chain --n N'; do printf '%s\\n' \"$h\" | grep -qF \"$g\" && printf '%s\\n' \"$u\" | grep -qF \"$g\" || { echo \"missing: $g\"; exit 1; }; done"
          ${KANESIM_CLI})
set_tests_properties(gen_help PROPERTIES LABELS unit)

# A mechanism that reaches far from the origin assembles: the rope ladder of
# 2000 rungs reaches x = 2000 m, where the closure rows' round-off (2e-13 m)
# is above 1e-13 of the length scale (projection.c's attainable violation).
add_test(NAME gen_check_far_from_origin
  COMMAND sh -c "\"$0\" gen ropeladder --n 2000 > \"$1/ropeladder2000.json\" && \"$0\" check \"$1/ropeladder2000.json\" | grep -qx 'dof=12000'"
          ${KANESIM_CLI} ${CMAKE_CURRENT_BINARY_DIR})
set_tests_properties(gen_check_far_from_origin PROPERTIES LABELS scene)
