add_executable(partrans partrans/main.cpp)
target_link_libraries(partrans PRIVATE partrans_app CLI11::CLI11 partrans_build_flags partrans_warnings partrans_sanitizers)
target_compile_definitions(partrans PRIVATE PARTRANS_VERSION="${PROJECT_VERSION}")
install(TARGETS partrans RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
