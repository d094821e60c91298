# -DKANESIM_SANITIZE=ON: AddressSanitizer + UndefinedBehaviorSanitizer on everything,
# plus float-cast-overflow (a double out of an integer's range converted to it;
# not part of -fsanitize=undefined) where the compiler accepts it.
# -DKANESIM_FUZZ=ON (clang): the same, with libFuzzer's coverage instrumentation
# on everything (-fsanitize=fuzzer-no-link); tests/fuzz.cmake builds the fuzzer.
include(CheckCCompilerFlag)
include(CheckCSourceCompiles)

# check_c_compiler_flag with the flag on the link line too (sanitizer runtimes).
function(kanesim_check_flag flag var)
  set(CMAKE_REQUIRED_LINK_OPTIONS ${flag})
  check_c_compiler_flag(${flag} ${var})
endfunction()

if(KANESIM_SANITIZE OR KANESIM_FUZZ)
  set(KANESIM_SANITIZERS address,undefined)
  kanesim_check_flag(-fsanitize=float-cast-overflow KANESIM_HAVE_FLOAT_CAST_OVERFLOW)
  if(KANESIM_HAVE_FLOAT_CAST_OVERFLOW)
    string(APPEND KANESIM_SANITIZERS ,float-cast-overflow)
  endif()
  # Every finding stops the program (gcc recovers from UBSan findings by default).
  add_compile_options(-fsanitize=${KANESIM_SANITIZERS} -fno-omit-frame-pointer
                      -fno-sanitize-recover=${KANESIM_SANITIZERS})
  add_link_options(-fsanitize=${KANESIM_SANITIZERS})
endif()

if(KANESIM_FUZZ)
  set(CMAKE_REQUIRED_FLAGS -fsanitize=fuzzer)
  set(CMAKE_REQUIRED_LINK_OPTIONS -fsanitize=fuzzer)
  check_c_source_compiles([[
#include <stddef.h>
#include <stdint.h>
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) { return data && size ? 0 : 0; }
]] KANESIM_HAVE_LIBFUZZER)
  unset(CMAKE_REQUIRED_FLAGS)
  unset(CMAKE_REQUIRED_LINK_OPTIONS)
  if(NOT KANESIM_HAVE_LIBFUZZER)
    message(FATAL_ERROR "KANESIM_FUZZ=ON needs a compiler with libFuzzer (-fsanitize=fuzzer): "
                        "clang with its runtime (Debian: clang, libclang-rt-14-dev), CC=clang")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()
