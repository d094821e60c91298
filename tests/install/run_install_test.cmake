# Install the build into a temporary prefix and use it as a user would
# (tests/install.cmake): consumer.c and consumer.cpp built through
# find_package(kanesim) and through pkg-config (shared library; consumer.c
# also statically, pkg-config --static), each run on SCENE and checked against
# the installed CLI's CSV for the same run: the same numbers, digit for digit.
#   cmake -DBUILD=... -DSRC=tests/install -DWORK=... -DCC=... [-DCXX=...] -DPKG_CONFIG=...
#         -DLIBDIR=lib -DSCENE=... [-DFLAGS="-fsanitize=..."] -P run_install_test.cmake
set(T_END 1)
set(DT 0.01)
set(COLUMNS pin1.q pin1.u pin4.Fx pin4.Fy)

# run(NAME COMMAND...): run it; on failure print its output and stop.
function(run name)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "install test: ${name} failed (${rc}):\n  ${ARGN}\n${out}\n${err}")
  endif()
  set(run_out "${out}" PARENT_SCOPE)
endfunction()

file(REMOVE_RECURSE ${WORK})
file(MAKE_DIRECTORY ${WORK})
set(P ${WORK}/prefix)
run("cmake --install" ${CMAKE_COMMAND} --install ${BUILD} --prefix ${P})
foreach(f bin/kanesim include/kanesim/version.h include/kanesim/export.h include/kanesim/sim.h
          ${LIBDIR}/libkanesim.so ${LIBDIR}/libkanesim.a ${LIBDIR}/pkgconfig/kanesim.pc
          ${LIBDIR}/cmake/kanesim/kanesimConfig.cmake ${LIBDIR}/cmake/kanesim/kanesimConfigVersion.cmake
          ${LIBDIR}/cmake/kanesim/kanesimTargets.cmake)
  if(NOT EXISTS ${P}/${f})
    message(FATAL_ERROR "install test: ${P}/${f} not installed")
  endif()
endforeach()

# The reference: the installed CLI's last row.
run("kanesim run" ${P}/bin/kanesim run ${SCENE} --t-end ${T_END} --dt-out ${DT} --reactions -o ${WORK}/cli.csv)
file(STRINGS ${WORK}/cli.csv lines)
list(GET lines 0 header)
list(GET lines -1 last)
string(REPLACE "," ";" header "${header}")
string(REPLACE "," ";" last "${last}")
set(expected "")
foreach(c IN LISTS COLUMNS)
  list(FIND header ${c} i)
  if(i LESS 0)
    message(FATAL_ERROR "install test: the CLI's CSV has no column ${c}")
  endif()
  list(GET last ${i} v)
  string(APPEND expected "${c}=${v}\n")
endforeach()

# check(NAME PROGRAM): its output equals the CLI's.
function(check name program)
  run(${name} ${program} ${SCENE} ${T_END} ${DT} ${COLUMNS})
  if(NOT run_out STREQUAL expected)
    message(FATAL_ERROR "install test: ${name} printed\n${run_out}the CLI's CSV has\n${expected}")
  endif()
  message(STATUS "${name}: equal to the CLI")
endfunction()

# 1. find_package(kanesim) (CMAKE_PREFIX_PATH).
set(with_cxx ON)
if(NOT CXX)
  set(with_cxx OFF)
  message(STATUS "install test: no C++ compiler found: the C++ consumer is left out")
endif()
run("configure the consumers" ${CMAKE_COMMAND} -S ${SRC} -B ${WORK}/cmake -DCMAKE_BUILD_TYPE=Release
    -DCMAKE_PREFIX_PATH=${P} -DCMAKE_C_COMPILER=${CC} -DCMAKE_CXX_COMPILER=${CXX} -DWITH_CXX=${with_cxx}
    "-DCMAKE_C_FLAGS=-Wall -Wextra -Werror ${FLAGS}" "-DCMAKE_CXX_FLAGS=-Wall -Wextra -Werror ${FLAGS}")
run("build the consumers" ${CMAKE_COMMAND} --build ${WORK}/cmake)
check("find_package: C" ${WORK}/cmake/consumer_c)
if(with_cxx)
  check("find_package: C++" ${WORK}/cmake/consumer_cxx)
endif()

# 2. pkg-config (PKG_CONFIG_PATH), the shared library found through an rpath.
set(ENV{PKG_CONFIG_PATH} ${P}/${LIBDIR}/pkgconfig)
run("pkg-config --cflags --libs kanesim" ${PKG_CONFIG} --cflags --libs kanesim)
string(STRIP "${run_out}" pc_flags)
separate_arguments(pc_flags UNIX_COMMAND "${pc_flags}")
separate_arguments(flags UNIX_COMMAND "-Wall -Wextra -Werror ${FLAGS}")
set(rpath -Wl,-rpath,${P}/${LIBDIR})
run("pkg-config: compile the C consumer" ${CC} ${flags} ${SRC}/consumer.c ${pc_flags} ${rpath} -o ${WORK}/pc_c)
check("pkg-config: C" ${WORK}/pc_c)
if(with_cxx)
  run("pkg-config: compile the C++ consumer" ${CXX} ${flags} ${SRC}/consumer.cpp ${pc_flags} ${rpath}
      -o ${WORK}/pc_cxx)
  check("pkg-config: C++" ${WORK}/pc_cxx)
endif()

# 3. pkg-config --static: libkanesim.a and every library it needs (Libs.private, Requires.private).
run("pkg-config --static --cflags --libs kanesim" ${PKG_CONFIG} --static --cflags --libs kanesim)
string(STRIP "${run_out}" pc_static)
separate_arguments(pc_static UNIX_COMMAND "${pc_static}")
list(TRANSFORM pc_static REPLACE "^-lkanesim$" "${P}/${LIBDIR}/libkanesim.a")
run("pkg-config --static: link the C consumer" ${CC} ${flags} ${SRC}/consumer.c ${pc_static} -o ${WORK}/pc_static_c)
check("pkg-config --static: C" ${WORK}/pc_static_c)
