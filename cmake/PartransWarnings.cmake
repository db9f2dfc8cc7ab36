# Warnings and sanitizers as interface targets: link them, never set global flags.
add_library(partrans_warnings INTERFACE)
target_compile_options(partrans_warnings INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion
  # A switch over a choice's enum without a case for one of its values (with_kernel, the
  # dispatches of the typed configuration) is a build error in every build, not a warning.
  -Werror=switch
  $<$<BOOL:${PARTRANS_WARNINGS_AS_ERRORS}>:-Werror>)

add_library(partrans_sanitizers INTERFACE)
if(PARTRANS_SANITIZE)
  # -fno-sanitize-recover: undefined behaviour stops the program (a failed test), where by
  # default it would only be printed.
  target_compile_options(partrans_sanitizers INTERFACE -fsanitize=address,undefined -fno-sanitize-recover=all
                         -fno-omit-frame-pointer)
  target_link_options(partrans_sanitizers INTERFACE -fsanitize=address,undefined)
endif()
