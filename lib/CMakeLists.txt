# libkanesim: one file per concern in src/, in folders by layer (src/README.md:
# a folder includes only from the folders below it; internal includes name the
# folder, e.g. "model/maximal.h"), public headers in include/kanesim/.
#
# One set of objects (kanesim_objects), compiled once, position-independent and
# with hidden symbols except the public API (KANESIM_API, kanesim/export.h),
# makes two libraries:
#   kanesim         static: what the CLI, the tests and the benches link. Hidden
#                   visibility does not matter in a static link, so they still
#                   reach every internal function. Installed as libkanesim.a.
#   kanesim_shared  shared libkanesim.so, exporting only the ks_ functions of
#                   the public headers (ctest exports checks it), its
#                   dependencies linked PRIVATE so a consumer needs nothing
#                   else. Installed and exported as kanesim::kanesim.
include(GNUInstallDirs)
file(GLOB_RECURSE KANESIM_LIB_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.c)
file(GLOB KANESIM_PUBLIC_HEADERS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/include/kanesim/*.h)
configure_file(${CMAKE_CURRENT_SOURCE_DIR}/include/kanesim/version.h.in
               ${CMAKE_CURRENT_BINARY_DIR}/include/kanesim/version.h @ONLY)
set(KANESIM_DEPENDENCIES
  SUNDIALS::ida SUNDIALS::arkode SUNDIALS::nvecserial SUNDIALS::nvecopenmp SUNDIALS::sunmatrixsparse SUNDIALS::sunlinsolklu
  SuiteSparse::KLU SuiteSparse::AMD SuiteSparse::COLAMD SuiteSparse::BTF
  SuiteSparse::SPQR SuiteSparse::CHOLMOD
  METIS::METIS PkgConfig::JANSSON EXPAT::EXPAT OpenMP::OpenMP_C ${LAPACK_LIBRARIES} m)
set(KANESIM_INCLUDE_DIRS
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)

add_library(kanesim_objects OBJECT ${KANESIM_LIB_SOURCES})
set_target_properties(kanesim_objects PROPERTIES
  POSITION_INDEPENDENT_CODE ON C_VISIBILITY_PRESET hidden)
target_include_directories(kanesim_objects
  PUBLIC ${KANESIM_INCLUDE_DIRS}
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(kanesim_objects PUBLIC ${KANESIM_DEPENDENCIES})
kanesim_warnings(kanesim_objects)
# HDF5: its headers here, the library opened by dlopen on first use in base/hdf5_load.c alone (by its soname,
# from the pkg-config library's real file: libhdf5_serial.so.103.3.1 -> libhdf5_serial.so.103), for the sink
# (sim/sink_hdf5.c) and the CLI's view and sweep (apps/CMakeLists.txt gives them the header's folders)
find_library(KANESIM_HDF5_LIBRARY NAMES hdf5 PATHS ${HDF5_LIBRARY_DIRS} NO_DEFAULT_PATH REQUIRED)
get_filename_component(_ks_hdf5_real ${KANESIM_HDF5_LIBRARY} REALPATH)
get_filename_component(_ks_hdf5_name ${_ks_hdf5_real} NAME)
string(REGEX REPLACE "^(.*\\.so\\.[0-9]+).*$" "\\1" KANESIM_HDF5_SONAME ${_ks_hdf5_name})
target_include_directories(kanesim_objects PRIVATE ${HDF5_INCLUDE_DIRS})
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/src/base/hdf5_load.c PROPERTIES
  COMPILE_DEFINITIONS KS_HDF5_SONAME="${KANESIM_HDF5_SONAME}")

add_library(kanesim STATIC $<TARGET_OBJECTS:kanesim_objects>)
target_include_directories(kanesim PUBLIC ${KANESIM_INCLUDE_DIRS})
target_link_libraries(kanesim PUBLIC ${KANESIM_DEPENDENCIES})

add_library(kanesim_shared SHARED $<TARGET_OBJECTS:kanesim_objects>)
# Before 1.0 a minor version may change the ABI: libkanesim.so.MAJOR.MINOR.
set_target_properties(kanesim_shared PROPERTIES
  OUTPUT_NAME kanesim EXPORT_NAME kanesim
  VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR})
target_include_directories(kanesim_shared PUBLIC ${KANESIM_INCLUDE_DIRS})
target_link_libraries(kanesim_shared PRIVATE ${KANESIM_DEPENDENCIES})
if(NOT KANESIM_SANITIZE AND NOT KANESIM_FUZZ) # (clang leaves the sanitizer runtimes to the program)
  target_link_options(kanesim_shared PRIVATE LINKER:--no-undefined)
endif()
add_library(kanesim::kanesim ALIAS kanesim_shared)

# --- install: libraries, headers, CMake package, pkg-config file ---
include(CMakePackageConfigHelpers)
set(KANESIM_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/kanesim)
install(TARGETS kanesim_shared EXPORT kanesimTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS kanesim ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(FILES ${KANESIM_PUBLIC_HEADERS} ${CMAKE_CURRENT_BINARY_DIR}/include/kanesim/version.h
  DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/kanesim)
install(EXPORT kanesimTargets NAMESPACE kanesim:: DESTINATION ${KANESIM_CMAKE_DIR})
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/kanesimConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/kanesimConfig.cmake INSTALL_DESTINATION ${KANESIM_CMAKE_DIR})
# Before 1.0 only the same MAJOR.MINOR is compatible (as the SOVERSION).
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/kanesimConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/kanesimConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/kanesimConfigVersion.cmake
  DESTINATION ${KANESIM_CMAKE_DIR})
include(KanesimPkgConfig)
kanesim_pkg_config(${CMAKE_CURRENT_BINARY_DIR}/kanesim.pc)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/kanesim.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
