# Warnings for our own targets: -Wall -Wextra and a few more, kept clean.
set(KANESIM_WARNINGS -Wall -Wextra -Wshadow -Wstrict-prototypes -Wmissing-prototypes
    -Wpointer-arith -Wformat=2 -Wno-unused-parameter)
if(CMAKE_C_COMPILER_ID MATCHES "Clang")
  # clang's -Wformat=2 also flags vsnprintf(fmt, ap) inside printf-like helpers
  # that lack __attribute__((format(printf, ...))) (lib/src/planar.c reason(),
  # the tests' strf / add / cat); gcc does not. gcc builds keep the check for
  # every other non-literal format.
  list(APPEND KANESIM_WARNINGS -Wno-format-nonliteral)
endif()
function(kanesim_warnings target)
  target_compile_options(${target} PRIVATE ${KANESIM_WARNINGS})
endfunction()
