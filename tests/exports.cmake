# The shared library libkanesim.so exports exactly the ks_ functions the public
# headers declare (KANESIM_API, kanesim/export.h; everything else hidden), so
# the list cannot drift from the headers (issue 17).
add_test(NAME exports
  COMMAND ${CMAKE_COMMAND} -DNM=${CMAKE_NM} -DCC=${CMAKE_C_COMPILER} -DLIB=$<TARGET_FILE:kanesim_shared>
          "-DINCLUDE=${PROJECT_SOURCE_DIR}/lib/include;${PROJECT_BINARY_DIR}/lib/include"
          -P ${KANESIM_TEST_DIR}/exports/check_exports.cmake)
set_tests_properties(exports PROPERTIES LABELS unit WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
