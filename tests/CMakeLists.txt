include(GoogleTest)

# One executable per test file, linked with what the file tests.
# SOURCE (default: NAME.cpp) builds a variant of another file's tests, with OPTIONS added to
# its compile flags (after partrans's own, so that a -march given there wins).
# A test of a partrans library that is not built (partrans_projection with
# PARTRANS_WITH_FFTW=OFF) is left out.
function(partrans_test name)
  cmake_parse_arguments(ARG "" "SOURCE" "LIBS;OPTIONS" ${ARGN})
  foreach(lib IN LISTS ARG_LIBS)
    if(lib MATCHES "^partrans_" AND NOT TARGET ${lib})
      message(STATUS "${name} is left out: ${lib} is not built")
      return()
    endif()
  endforeach()
  if(NOT ARG_SOURCE)
    set(ARG_SOURCE ${name}.cpp)
  endif()
  add_executable(${name} ${ARG_SOURCE})
  target_link_libraries(${name} PRIVATE partrans_build_flags ${ARG_LIBS} GTest::gtest_main partrans_warnings
                        partrans_sanitizers)
  if(ARG_OPTIONS)
    add_library(${name}_options INTERFACE)
    target_compile_options(${name}_options INTERFACE ${ARG_OPTIONS})
    target_link_libraries(${name} PRIVATE ${name}_options)
  endif()
  target_compile_definitions(${name} PRIVATE
    PARTRANS_SOURCE_DIR="${PROJECT_SOURCE_DIR}" PARTRANS_BINARY_DIR="${PROJECT_BINARY_DIR}")
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tests)
  # Tests run two at a time (ctest -j2) on two cores: threads that sleep at barriers instead
  # of spinning keep the oversubscribed runs from crawling.
  gtest_discover_tests(${name} TEST_PREFIX "${name}." WORKING_DIRECTORY ${PROJECT_BINARY_DIR} DISCOVERY_TIMEOUT 60
                       PROPERTIES ENVIRONMENT "OMP_WAIT_POLICY=PASSIVE")
endfunction()

add_subdirectory(core)
if(PARTRANS_BUILD_IO)
  add_subdirectory(io)
endif()
if(PARTRANS_BUILD_APP)
  add_subdirectory(app)
endif()
# Every public header compiles on its own (part of the default build).
add_subdirectory(headers)

# find_package(partrans) works for another project: installs into a scratch prefix in the
# build tree, then builds and runs tests/find_package (every installed library) and, with
# partrans_io, examples/07_cpp_api against it.
string(REPLACE ";" "," components "${PARTRANS_COMPONENTS}")
set(find_package_args -DBINARY_DIR=${PROJECT_BINARY_DIR} -DSOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/find_package
    -DCOMPONENTS=${components})
if(PARTRANS_BUILD_IO)
  list(APPEND find_package_args -DEXAMPLE_DIR=${PROJECT_SOURCE_DIR}/examples/07_cpp_api)
endif()
if(PARTRANS_SANITIZE)
  list(APPEND find_package_args -DSANITIZE=ON)
endif()
add_test(NAME find_package COMMAND ${CMAKE_COMMAND} ${find_package_args}
         -P ${CMAKE_CURRENT_SOURCE_DIR}/find_package/run.cmake)
