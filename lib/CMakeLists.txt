# libkanesim: one file per concern in src/, in folders by layer (src/README.md:
# a folder includes only from the folders below it; internal includes name the
# folder, e.g. "model/maximal.h"), public headers in include/kanesim/.
file(GLOB_RECURSE KANESIM_LIB_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.c)
configure_file(${CMAKE_CURRENT_SOURCE_DIR}/include/kanesim/version.h.in
               ${CMAKE_CURRENT_BINARY_DIR}/include/kanesim/version.h @ONLY)
add_library(kanesim STATIC ${KANESIM_LIB_SOURCES})
target_include_directories(kanesim
  PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include ${CMAKE_CURRENT_BINARY_DIR}/include
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(kanesim PUBLIC
  SUNDIALS::ida SUNDIALS::nvecserial SUNDIALS::nvecopenmp SUNDIALS::sunmatrixsparse SUNDIALS::sunlinsolklu
  SuiteSparse::KLU SuiteSparse::AMD SuiteSparse::COLAMD SuiteSparse::BTF
  SuiteSparse::SPQR SuiteSparse::CHOLMOD
  METIS::METIS PkgConfig::JANSSON OpenMP::OpenMP_C ${LAPACK_LIBRARIES} m)
kanesim_warnings(kanesim)
