# Tests: one program per module (test_<module>.c), scene tests, labelled
# unit / scene / slow so a quick run can leave the slow ones out.
# Each area registers its tests in its own tests/<area>.cmake.
set(KANESIM_CLI $<TARGET_FILE:kanesim_cli>)
set(KANESIM_TEST_DIR ${CMAKE_CURRENT_SOURCE_DIR})
set(KANESIM_SCENE_DIR ${PROJECT_SOURCE_DIR}/apps/scenes)
file(GLOB_RECURSE KANESIM_SRC_HEADERS ${PROJECT_SOURCE_DIR}/lib/src/*.h)
set(KANESIM_SRC_FOLDERS "")
foreach(h IN LISTS KANESIM_SRC_HEADERS)
  get_filename_component(d ${h} DIRECTORY)
  list(APPEND KANESIM_SRC_FOLDERS ${d})
endforeach()
list(REMOVE_DUPLICATES KANESIM_SRC_FOLDERS)

# ks_test_program(NAME SOURCES... ): a test executable linked with the library.
function(ks_test_program name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE kanesim)
  # lib/src for "folder/header.h"; each layer folder too, so that a test may name a module's header alone
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/lib/src ${KANESIM_SRC_FOLDERS} ${CMAKE_CURRENT_SOURCE_DIR})
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  kanesim_warnings(${name})
endfunction()

file(GLOB KANESIM_TEST_AREAS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cmake)
foreach(area IN LISTS KANESIM_TEST_AREAS)
  include(${area})
endforeach()

# The split solver for two cores (lib/src/split_solver.c): plan, bitwise thread independence, backward error.
ks_test_program(test_split_solver ${KANESIM_TEST_DIR}/test_split_solver.c)
add_test(NAME split_solver.solve COMMAND test_split_solver solve)
set_tests_properties(split_solver.solve PROPERTIES LABELS unit)
add_test(NAME split_solver.sim COMMAND test_split_solver sim)
set_tests_properties(split_solver.sim PROPERTIES LABELS scene)

# Planar-mode output rows from the planar system (no 3-D acceleration system): against the 3-D path on the constraints.
ks_test_program(test_planar_memory ${KANESIM_TEST_DIR}/test_planar_memory.c)
foreach(case rows fallback)
  add_test(NAME planar_memory.${case} COMMAND test_planar_memory ${case} ${KANESIM_SCENE_DIR})
  set_tests_properties(planar_memory.${case} PROPERTIES LABELS unit)
endforeach()

# Joint path through singular configurations of its loops (issue #5): gen fourbars --n 8 at rtol 1e-11.
add_test(NAME joint_loops.singular COMMAND test_joint_loops singular ${KANESIM_SCENE_DIR})
set_tests_properties(joint_loops.singular PROPERTIES LABELS scene)
