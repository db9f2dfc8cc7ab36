# Each public header compiles on its own: for every header under include/partrans, a generated
# source that includes only that header (twice, so that a missing #pragma once shows too),
# compiled against the library of its layer alone: the core's headers against partrans_core,
# io's against partrans_io, app's against partrans_app. `ninja header_check` builds them all;
# they are part of the default build.
add_custom_target(header_check)
foreach(layer core io app)
  set(lib partrans_${layer})
  if(NOT TARGET ${lib})
    continue()
  endif()
  file(GLOB_RECURSE headers CONFIGURE_DEPENDS RELATIVE ${PROJECT_SOURCE_DIR}/include
       ${PROJECT_SOURCE_DIR}/include/partrans/${layer}/*.hpp)
  set(sources)
  foreach(header IN LISTS headers)
    string(REGEX REPLACE "[/.]" "_" stem "${header}")
    set(source ${CMAKE_CURRENT_BINARY_DIR}/${layer}/${stem}.cpp)
    file(CONFIGURE OUTPUT ${source} CONTENT "#include \"${header}\"\n#include \"${header}\"\n" @ONLY)
    list(APPEND sources ${source})
  endforeach()
  add_library(header_check_${layer} OBJECT ${sources})
  target_link_libraries(header_check_${layer} PRIVATE ${lib} partrans_build_flags partrans_warnings)
  add_dependencies(header_check header_check_${layer})
endforeach()
# The same as a test, so that `ctest -R header_check` reports it (up to date after a build).
add_test(NAME header_check COMMAND ${CMAKE_COMMAND} --build ${PROJECT_BINARY_DIR} --target header_check)
