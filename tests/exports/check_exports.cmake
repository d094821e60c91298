# The shared library exports exactly the functions the public headers declare.
#   cmake -DNM=nm -DCC=cc -DLIB=libkanesim.so -DINCLUDE="dir;dir" -P check_exports.cmake
# The declared names: every ks_NAME( in the preprocessed headers (all of
# include/kanesim/*.h and the generated version.h; comments and macros gone).
# The exported names: nm -D --defined-only. A function declared but hidden (a
# declaration without KANESIM_API) or exported but not declared (an internal
# function leaking out) fails the test, named. Compiler-made OpenMP locks
# (.gomp_critical_user_*) are not counted.
foreach(v NM CC LIB INCLUDE)
  if(NOT DEFINED ${v})
    message(FATAL_ERROR "check_exports: -D${v}=... missing")
  endif()
endforeach()

set(headers "")
set(flags "")
foreach(dir IN LISTS INCLUDE)
  file(GLOB h ${dir}/kanesim/*.h)
  list(APPEND headers ${h})
  list(APPEND flags -I${dir})
endforeach()
list(SORT headers)
set(all "")
foreach(h IN LISTS headers)
  string(APPEND all "#include \"${h}\"\n")
endforeach()
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/exports_all.c "${all}")
execute_process(COMMAND ${CC} -E -P ${flags} ${CMAKE_CURRENT_BINARY_DIR}/exports_all.c
  OUTPUT_VARIABLE pre RESULT_VARIABLE rc ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "check_exports: preprocessing the headers failed: ${err}")
endif()
string(REGEX MATCHALL "[^A-Za-z0-9_]ks_[A-Za-z0-9_]+[ \t\n]*\\(" calls "${pre}")
set(declared "")
foreach(c IN LISTS calls)
  string(REGEX REPLACE "^.(ks_[A-Za-z0-9_]+).*" "\\1" name "${c}")
  list(APPEND declared ${name})
endforeach()
list(REMOVE_DUPLICATES declared)
list(SORT declared)

execute_process(COMMAND ${NM} -D --defined-only -P ${LIB}
  OUTPUT_VARIABLE syms RESULT_VARIABLE rc ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "check_exports: ${NM} -D ${LIB} failed: ${err}")
endif()
string(REPLACE "\n" ";" lines "${syms}")
set(exported "")
foreach(l IN LISTS lines)
  # (.gomp_critical_user_*: the lock of an OpenMP critical section or
  # reduction, global by the OpenMP ABI, which clang's libomp lowering exports;
  # not a C identifier, so never part of an API)
  if(l MATCHES "^\\.gomp_critical_user_")
    continue()
  endif()
  if(l MATCHES "^([^ ]+) ")
    list(APPEND exported ${CMAKE_MATCH_1})
  endif()
endforeach()
list(REMOVE_DUPLICATES exported)
list(SORT exported)

set(hidden ${declared})
list(REMOVE_ITEM hidden ${exported})
set(extra ${exported})
list(REMOVE_ITEM extra ${declared})
list(LENGTH declared nd)
list(LENGTH exported ne)
if(hidden OR extra)
  string(REPLACE ";" " " hidden "${hidden}")
  string(REPLACE ";" " " extra "${extra}")
  message(FATAL_ERROR "check_exports: ${nd} functions declared in the public headers, ${ne} symbols exported\n"
                      "  declared but not exported (KANESIM_API missing, or not defined): ${hidden}\n"
                      "  exported but not declared in a public header: ${extra}")
endif()
message(STATUS "check_exports: the ${ne} exported symbols are the ${nd} functions of the public headers")
