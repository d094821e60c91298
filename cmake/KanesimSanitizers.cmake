# -DKANESIM_SANITIZE=ON: AddressSanitizer + UndefinedBehaviorSanitizer on everything,
# plus float-cast-overflow (a double out of an integer's range converted to it;
# not part of -fsanitize=undefined) where the compiler accepts it.
include(CheckCCompilerFlag)

# check_c_compiler_flag with the flag on the link line too (sanitizer runtimes).
function(kanesim_check_flag flag var)
  set(CMAKE_REQUIRED_LINK_OPTIONS ${flag})
  check_c_compiler_flag(${flag} ${var})
endfunction()

if(KANESIM_SANITIZE)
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

