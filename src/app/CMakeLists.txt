# The application layer: case files, expressions, running a case. Used by the command line
# and by the tests that run whole cases.
add_library(partrans_app STATIC case_file.cpp expression.cpp run_case.cpp verify.cpp inspect.cpp)
target_include_directories(partrans_app PUBLIC ${PROJECT_SOURCE_DIR}/include PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(partrans_app
  PUBLIC partrans_core partrans_io partrans_projection
  PRIVATE tomlplusplus::tomlplusplus muparser::muparser nlohmann_json::nlohmann_json partrans_warnings partrans_sanitizers)
target_compile_definitions(partrans_app PRIVATE PARTRANS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
