# The Python module's tests (lib/python; tests/python/test_*.py, unittest files run by pytest),
# one ctest each (python.load, python.run, ...), run with the interpreter the
# module is built for (Debian's /usr/bin/python3 unless -DPython3_EXECUTABLE
# chose another) against build/python, beside the CLI they compare with; and
# python.install: cmake --install into a temporary prefix, the module imported
# from there. Without the module (KANESIM_BUILD_PYTHON=OFF) one test says so
# and is skipped.
#
# Sanitizer builds (gcc): the module is instrumented but python3 is not, and
# ASan's runtime must come first in the process, so the tests preload gcc's
# libasan (LD_PRELOAD) and turn leak detection off (the interpreter keeps
# its objects at exit, which LeakSanitizer would report as leaks); UBSan and
# ASan's other checks stay on. With clang's sanitizers (runtime linked into
# programs, not modules) the tests are skipped.
set(_ks_py_skip "")
if(NOT TARGET kanesim_python)
  set(_ks_py_skip "the Python module is not built (KANESIM_BUILD_PYTHON=OFF: see cmake's configure output)")
endif()
set(_ks_py_env
  PYTHONPATH=${PROJECT_BINARY_DIR}/python PYTHONDONTWRITEBYTECODE=1
  KANESIM_CLI=${KANESIM_CLI} KANESIM_SCENES=${KANESIM_SCENE_DIR})
if(_ks_py_skip STREQUAL "" AND (KANESIM_SANITIZE OR KANESIM_FUZZ))
  if(CMAKE_C_COMPILER_ID STREQUAL "GNU" AND NOT KANESIM_FUZZ)
    execute_process(COMMAND ${CMAKE_C_COMPILER} -print-file-name=libasan.so
                    OUTPUT_VARIABLE _ks_libasan OUTPUT_STRIP_TRAILING_WHITESPACE)
    if(EXISTS "${_ks_libasan}")
      list(APPEND _ks_py_env LD_PRELOAD=${_ks_libasan} ASAN_OPTIONS=detect_leaks=0)
    else()
      set(_ks_py_skip "a sanitizer build, and ${CMAKE_C_COMPILER} names no libasan.so to preload into python3")
    endif()
  else()
    set(_ks_py_skip "a sanitizer build with ${CMAKE_C_COMPILER_ID} (its ASan runtime is linked into programs, not into a Python module)")
  endif()
endif()

if(NOT _ks_py_skip STREQUAL "")
  add_test(NAME python COMMAND ${CMAKE_COMMAND} -E echo "python: skipped: ${_ks_py_skip}")
  set_tests_properties(python PROPERTIES LABELS unit SKIP_REGULAR_EXPRESSION "skipped")
  return()
endif()

# pytest (Debian python3-pytest, .ci/setup) runs the unittest files when it is there; else each file runs itself
execute_process(COMMAND ${KANESIM_PYTHON_EXECUTABLE} -c "import pytest" RESULT_VARIABLE _ks_no_pytest
                OUTPUT_QUIET ERROR_QUIET)
if(_ks_no_pytest EQUAL 0)
  set(_ks_py_runner ${KANESIM_PYTHON_EXECUTABLE} -m pytest -q -p no:cacheprovider)
else()
  message(STATUS "kanesim: pytest not found for ${KANESIM_PYTHON_EXECUTABLE}: the Python tests run as unittest files")
  set(_ks_py_runner ${KANESIM_PYTHON_EXECUTABLE})
endif()
file(GLOB _ks_py_tests CONFIGURE_DEPENDS ${KANESIM_TEST_DIR}/python/test_*.py)
foreach(file IN LISTS _ks_py_tests)
  get_filename_component(name ${file} NAME_WE)
  string(REGEX REPLACE "^test_" "python." name ${name})
  add_test(NAME ${name} COMMAND ${_ks_py_runner} ${file})
  set_tests_properties(${name} PROPERTIES LABELS unit ENVIRONMENT "${_ks_py_env}" TIMEOUT 300)
endforeach()

# the module as cmake --install puts it: imported from the prefix alone
add_test(NAME python.install
  COMMAND ${KANESIM_PYTHON_EXECUTABLE} ${KANESIM_TEST_DIR}/python/check_install.py
          ${CMAKE_COMMAND} ${PROJECT_BINARY_DIR} ${CMAKE_CURRENT_BINARY_DIR}/python_install ${KANESIM_PYTHON_INSTALL_DIR})
set_tests_properties(python.install PROPERTIES LABELS scene ENVIRONMENT "${_ks_py_env}" TIMEOUT 300)
