# Fuzzing (tests/fuzz/): the harness fuzz_scene.c takes any bytes as a scene
# text through ks_scene_load_string -> ks_model_compile -> ks_sim_create and a
# few short advances on each formulation.
# * fuzz.corpus (every build, any compiler): fuzz_replay feeds each file of
#   tests/fuzz/corpus/ (seeds, inputs kept by the fuzzer, crash-* reproducers)
#   to the harness, so a crash once found stays a test.
# * Reproducers of bugs still open are listed in tests/fuzz/open.txt: left out
#   of fuzz.corpus, each kept as a disabled test fuzz.NAME.
# * -DKANESIM_FUZZ=ON (clang with libFuzzer): the fuzzer itself, build/fuzz/fuzz_scene;
#   run it as .ci/run does, e.g.
#     fuzz_scene -dict=tests/fuzz/scene.dict -max_len=4096 -timeout=2 -rss_limit_mb=2048 NEW_DIR tests/fuzz/corpus
set(KANESIM_FUZZ_DIR ${CMAKE_CURRENT_SOURCE_DIR}/fuzz)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${KANESIM_FUZZ_DIR}/open.txt)
file(STRINGS ${KANESIM_FUZZ_DIR}/open.txt KANESIM_FUZZ_OPEN REGEX "^[^#]")
list(TRANSFORM KANESIM_FUZZ_OPEN STRIP)

ks_test_program(fuzz_replay ${KANESIM_FUZZ_DIR}/fuzz_replay.c ${KANESIM_FUZZ_DIR}/fuzz_scene.c)
set(_ks_fuzz_except)
foreach(name IN LISTS KANESIM_FUZZ_OPEN)
  list(APPEND _ks_fuzz_except --except ${name})
  add_test(NAME fuzz.${name} COMMAND fuzz_replay ${KANESIM_FUZZ_DIR}/corpus/${name})
  set_tests_properties(fuzz.${name} PROPERTIES LABELS unit DISABLED TRUE)
endforeach()
add_test(NAME fuzz.corpus COMMAND fuzz_replay ${_ks_fuzz_except} ${KANESIM_FUZZ_DIR}/corpus)
set_tests_properties(fuzz.corpus PROPERTIES LABELS unit)

if(KANESIM_FUZZ)
  add_executable(fuzz_scene ${KANESIM_FUZZ_DIR}/fuzz_scene.c)
  target_link_libraries(fuzz_scene PRIVATE kanesim)
  target_compile_options(fuzz_scene PRIVATE -fsanitize=fuzzer)
  target_link_options(fuzz_scene PRIVATE -fsanitize=fuzzer)
  set_target_properties(fuzz_scene PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/fuzz)
  kanesim_warnings(fuzz_scene)
endif()
