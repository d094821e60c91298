cmake_minimum_required(VERSION 3.18)
project(kanesim VERSION 0.1.0 LANGUAGES C)

set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
# -std=c11 (no extensions) hides POSIX from <time.h>, <stdio.h>, <stdlib.h>:
# clock_gettime / CLOCK_MONOTONIC, open_memstream, setenv, strdup. Ask for
# POSIX.1-2008 everywhere instead of relying on -fopenmp's _REENTRANT (gcc).
add_compile_definitions(_POSIX_C_SOURCE=200809L)

option(KANESIM_SANITIZE "Build with AddressSanitizer and UBSan" OFF)
option(KANESIM_FUZZ "Build the libFuzzer harness tests/fuzz/ (clang; implies the sanitizers)" OFF)
option(KANESIM_BUILD_TESTS "Build the test suite" ON)
option(KANESIM_BUILD_BENCH "Build the benchmarks" ON)

include(KanesimWarnings)
include(KanesimSanitizers)

find_package(SUNDIALS 6 REQUIRED COMPONENTS ida arkode nvecserial nvecopenmp sunmatrixsparse sunlinsolklu)
find_package(SuiteSparse REQUIRED COMPONENTS KLU AMD COLAMD BTF SPQR CHOLMOD)
find_package(METIS REQUIRED)
find_package(OpenMP REQUIRED COMPONENTS C)
find_package(PkgConfig REQUIRED)
pkg_check_modules(JANSSON REQUIRED IMPORTED_TARGET jansson)
# HDF5 output (lib/src/sim/sink_hdf5.c): Debian libhdf5-dev's serial build (its plain hdf5.pc is the MPI one)
pkg_check_modules(HDF5 REQUIRED IMPORTED_TARGET hdf5-serial)
find_package(LAPACK REQUIRED)
find_package(EXPAT REQUIRED) # URDF / MJCF import (lib/src/scene/xml_model.c); Debian libexpat1-dev

set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

add_subdirectory(lib)
add_subdirectory(lib/python) # the Python module: KANESIM_BUILD_PYTHON, lib/python/CMakeLists.txt
add_subdirectory(apps)
if(KANESIM_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(KANESIM_BUILD_BENCH)
  add_subdirectory(bench)
endif()
