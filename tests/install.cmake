# An installed kanesim used as a user would (issue 17): `cmake --install` of
# this build into a temporary prefix, then a C and a C++ program
# (tests/install/consumer.c, consumer.cpp) built against the installed tree
# through find_package(kanesim) and through pkg-config (and the C one against
# libkanesim.a with pkg-config --static), each checked against the installed
# CLI's CSV for the rhombic linkage (a joint coordinate, a rate, a joint load).
# The C++ compiler is found next to the C one (clang-14 -> clang++-14), else the
# first c++ / g++ / clang++; without one the C++ programs are left out.
# Sanitizer builds: the library calls the sanitizers' runtimes, so the
# consumers are built with the same -fsanitize flags; that needs the GNU
# toolchain (gcc's runtimes), other compilers skip the test there.
get_filename_component(_ks_cc_name ${CMAKE_C_COMPILER} NAME)
string(REGEX REPLACE "^gcc" "g++" _ks_cxx_guess ${_ks_cc_name})
string(REGEX REPLACE "^clang" "clang++" _ks_cxx_guess ${_ks_cxx_guess})
string(REGEX REPLACE "^cc$" "c++" _ks_cxx_guess ${_ks_cxx_guess})
get_filename_component(_ks_cc_dir ${CMAKE_C_COMPILER} DIRECTORY)
find_program(KANESIM_INSTALL_CXX NAMES ${_ks_cxx_guess} c++ g++ clang++ HINTS ${_ks_cc_dir} NO_CACHE)
set(_ks_install_flags "")
set(_ks_install_skip 0)
if(KANESIM_SANITIZE OR KANESIM_FUZZ)
  set(_ks_install_flags "-fsanitize=${KANESIM_SANITIZERS}")
  if(NOT CMAKE_C_COMPILER_ID STREQUAL "GNU" OR KANESIM_FUZZ)
    set(_ks_install_skip 1)
  endif()
endif()
if(_ks_install_skip)
  add_test(NAME install COMMAND ${CMAKE_COMMAND} -E echo
    "install: skipped: a sanitizer build with ${CMAKE_C_COMPILER_ID} (the consumers need its sanitizer runtimes)")
  set_tests_properties(install PROPERTIES SKIP_REGULAR_EXPRESSION "skipped")
else()
  add_test(NAME install
    COMMAND ${CMAKE_COMMAND} -DBUILD=${PROJECT_BINARY_DIR} -DSRC=${KANESIM_TEST_DIR}/install
            -DWORK=${CMAKE_CURRENT_BINARY_DIR}/install -DCC=${CMAKE_C_COMPILER} -DCXX=${KANESIM_INSTALL_CXX}
            -DPKG_CONFIG=${PKG_CONFIG_EXECUTABLE} -DLIBDIR=${CMAKE_INSTALL_LIBDIR}
            -DSCENE=${KANESIM_SCENE_DIR}/rhombic_linkage.json "-DFLAGS=${_ks_install_flags}"
            -P ${KANESIM_TEST_DIR}/install/run_install_test.cmake)
endif()
set_tests_properties(install PROPERTIES LABELS scene TIMEOUT 300)
