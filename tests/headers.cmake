# The public headers compile as C (each alone, C11) and as C++, and a C++
# program links against the library through them (the extern "C" guards:
# without them ks_version() is an undefined C++ symbol), and ks_version()
# matches the headers' KANESIM_VERSION_STRING (issue 17).
find_program(KANESIM_CXX NAMES c++ g++ clang++ clang++-14)
set(KANESIM_CXX_SAN "")
if(KANESIM_SANITIZE OR KANESIM_FUZZ) # the library carries the sanitizers' calls: link their runtimes
  set(KANESIM_CXX_SAN "-fsanitize=address,undefined")
endif()
if(KANESIM_CXX)
  add_test(NAME headers.cxx
    COMMAND sh -c "{ for h in \"$0\"/kanesim/*.h; do printf '#include \"%s\"\\n' \"$h\"; done; printf '#include \"kanesim/version.h\"\\nint main() { return ks_version()[0] == 0; }\\n'; } > headers_cxx.cpp && \"$1\" -Wall -Werror -I\"$0\" -I\"$2\" headers_cxx.cpp \"$3\" $4 -o headers_cxx && ./headers_cxx"
            ${PROJECT_SOURCE_DIR}/lib/include ${KANESIM_CXX} ${PROJECT_BINARY_DIR}/lib/include $<TARGET_FILE:kanesim>
            "${KANESIM_CXX_SAN}")
  set_tests_properties(headers.cxx PROPERTIES LABELS unit WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
endif()
add_test(NAME headers.c
  COMMAND sh -c "for h in \"$0\"/kanesim/*.h \"$2\"/kanesim/version.h; do printf '#include \"%s\"\\nint main(void) { return 0; }\\n' \"$h\" | \"$1\" -x c -std=c11 -fsyntax-only -Wall -Werror -I\"$0\" -I\"$2\" - || exit 1; done"
          ${PROJECT_SOURCE_DIR}/lib/include ${CMAKE_C_COMPILER} ${PROJECT_BINARY_DIR}/lib/include)
set_tests_properties(headers.c PROPERTIES LABELS unit)
ks_test_program(test_version ${KANESIM_TEST_DIR}/test_version.c)
add_test(NAME version COMMAND test_version)
set_tests_properties(version PROPERTIES LABELS unit)
