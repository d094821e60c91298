# The Python module kanesim (module.c, model.c, simulation.c, result.c: the CPython C
# API over the public kanesim API only, numpy arrays), built when
# KANESIM_BUILD_PYTHON is ON, or AUTO (the default) and a Python 3 interpreter
# with its development files and NumPy is found; Debian's own /usr/bin/python3
# is the one looked at first (python3-dev, python3-numpy belong to it; another
# python3 earlier on PATH, e.g. pyenv's, may lack numpy):
# -DPython3_EXECUTABLE=... chooses another.
#
# build/python/kanesim.cpython-*.so: PYTHONPATH=build/python python3 -c 'import kanesim'.
# The module links the static libkanesim (position-independent) with its
# symbols kept inside (--exclude-libs), so it needs no libkanesim.so at run
# time, only the Debian libraries the library links (SUNDIALS, SuiteSparse, ...).
# cmake --install puts it in KANESIM_PYTHON_INSTALL_DIR, relative to the prefix:
# lib/python3.X/dist-packages for Debian's python3 (which searches it under
# /usr/local), lib/python3.X/site-packages for other interpreters.
set(KANESIM_BUILD_PYTHON AUTO CACHE STRING
    "Build the Python module kanesim (lib/python): ON, OFF, or AUTO (ON when Python 3 with its headers and NumPy is found)")
set_property(CACHE KANESIM_BUILD_PYTHON PROPERTY STRINGS AUTO ON OFF)
if(NOT KANESIM_BUILD_PYTHON) # OFF (AUTO is not a false constant)
  message(STATUS "kanesim: the Python module is not built: KANESIM_BUILD_PYTHON=${KANESIM_BUILD_PYTHON}")
  return()
endif()
# AUTO is decided again at each configure, so installing python3-numpy later
# is enough (an option() would keep its first OFF in the cache)
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "The Python interpreter of the kanesim module")
endif()
find_package(Python3 COMPONENTS Interpreter Development.Module NumPy)
if(NOT Python3_FOUND)
  set(_ks_python_why "no Python 3 with its headers and NumPy (${Python3_EXECUTABLE}; Debian: python3-dev python3-numpy)")
  if(KANESIM_BUILD_PYTHON STREQUAL "AUTO")
    message(STATUS "kanesim: the Python module is not built: ${_ks_python_why}")
    return()
  endif()
  message(FATAL_ERROR "KANESIM_BUILD_PYTHON=${KANESIM_BUILD_PYTHON} needs ${_ks_python_why}")
endif()
message(STATUS "kanesim: the Python module for ${Python3_EXECUTABLE} (${Python3_VERSION}, NumPy ${Python3_NumPy_VERSION})")
# for tests/python.cmake (the directory scope of find_package ends here)
set(KANESIM_PYTHON_EXECUTABLE ${Python3_EXECUTABLE} CACHE INTERNAL "The interpreter the module is built for")

execute_process(COMMAND ${Python3_EXECUTABLE} -c "import sysconfig; print(sysconfig.get_default_scheme())"
                OUTPUT_VARIABLE _ks_python_scheme OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
set(_ks_python_dir site-packages)
if(_ks_python_scheme STREQUAL "posix_local") # Debian's python3
  set(_ks_python_dir dist-packages)
endif()
set(KANESIM_PYTHON_INSTALL_DIR "lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/${_ks_python_dir}"
    CACHE PATH "Where cmake --install puts the Python module (relative: under the prefix)")

Python3_add_library(kanesim_python MODULE WITH_SOABI module.c model.c simulation.c result.c)
set_target_properties(kanesim_python PROPERTIES
  OUTPUT_NAME kanesim
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python
  C_VISIBILITY_PRESET hidden)
target_link_libraries(kanesim_python PRIVATE kanesim Python3::NumPy)
target_link_options(kanesim_python PRIVATE LINKER:--exclude-libs,ALL)
kanesim_warnings(kanesim_python)
install(TARGETS kanesim_python LIBRARY DESTINATION ${KANESIM_PYTHON_INSTALL_DIR})
