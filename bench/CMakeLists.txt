# Benchmarks: built with the project, never run by the test command.
# Each area registers its programs in its own bench/<area>.cmake.
#
# A benchmark measures what users get, so it sees the public headers only
# (lib/include/kanesim): a private include does not compile. The studies of
# library internals in bench/modules/ (README.md there) are the exception:
# they see lib/src as the tests do.

# ks_bench_program(NAME SOURCES...): a benchmark on the public API.
function(ks_bench_program name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE kanesim)
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bench)
  kanesim_warnings(${name})
endfunction()

# ks_module_study(NAME SOURCES...): a study of internal modules (bench/modules/), with lib/src.
function(ks_module_study name)
  ks_bench_program(${name} ${ARGN})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/lib/src)
endfunction()

file(GLOB KANESIM_BENCH_AREAS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cmake
     ${CMAKE_CURRENT_SOURCE_DIR}/modules/*.cmake)
foreach(area IN LISTS KANESIM_BENCH_AREAS)
  include(${area})
endforeach()
