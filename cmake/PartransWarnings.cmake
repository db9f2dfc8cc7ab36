# Warnings and sanitizers as interface targets: link them, never set global flags.
add_library(partrans_warnings INTERFACE)
target_compile_options(partrans_warnings INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion
  $<$<BOOL:${PARTRANS_WARNINGS_AS_ERRORS}>:-Werror>)

add_library(partrans_sanitizers INTERFACE)
if(PARTRANS_SANITIZE)
  target_compile_options(partrans_sanitizers INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer)
  target_link_options(partrans_sanitizers INTERFACE -fsanitize=address,undefined)
endif()
