include(GoogleTest)

# One executable per test file, linked with what the file tests.
# SOURCE (default: NAME.cpp) builds a variant of another file's tests, with OPTIONS added to
# its compile flags.
function(partrans_test name)
  cmake_parse_arguments(ARG "" "SOURCE" "LIBS;OPTIONS" ${ARGN})
  if(NOT ARG_SOURCE)
    set(ARG_SOURCE ${name}.cpp)
  endif()
  add_executable(${name} ${ARG_SOURCE})
  target_compile_options(${name} PRIVATE ${ARG_OPTIONS})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest_main partrans_warnings partrans_sanitizers)
  target_compile_definitions(${name} PRIVATE
    PARTRANS_SOURCE_DIR="${PROJECT_SOURCE_DIR}" PARTRANS_BINARY_DIR="${PROJECT_BINARY_DIR}")
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tests)
  # Tests run two at a time (ctest -j2) on two cores: threads that sleep at barriers instead
  # of spinning keep the oversubscribed runs from crawling.
  gtest_discover_tests(${name} TEST_PREFIX "${name}." WORKING_DIRECTORY ${PROJECT_BINARY_DIR} DISCOVERY_TIMEOUT 60
                       PROPERTIES ENVIRONMENT "OMP_WAIT_POLICY=PASSIVE")
endfunction()

add_subdirectory(core)
add_subdirectory(io)
add_subdirectory(app)

# find_package(partrans) works for another project (installs into the build tree first).
add_test(NAME find_package COMMAND ${CMAKE_COMMAND} -DBINARY_DIR=${PROJECT_BINARY_DIR}
         -DSOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/find_package -P ${CMAKE_CURRENT_SOURCE_DIR}/find_package/run.cmake)
