cmake_minimum_required(VERSION 3.25)
# VTK's CMake package needs the C language enabled.
project(partrans VERSION 0.1.0 DESCRIPTION "Tracer transport by particles in gridded velocity fields"
        LANGUAGES C CXX)

option(PARTRANS_BUILD_TESTS "Build the GoogleTest suite" ON)
option(PARTRANS_BUILD_BENCH "Build the Google Benchmark programs" ON)
option(PARTRANS_WARNINGS_AS_ERRORS "Treat compiler warnings as errors" OFF)
option(PARTRANS_SANITIZE "Build with address and undefined-behaviour sanitizers" OFF)
option(PARTRANS_NATIVE "Optimise for the processor of the build machine (-march=native)" ON)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

list(APPEND CMAKE_MODULE_PATH ${PROJECT_SOURCE_DIR}/cmake)
# The kernel loops run 2 to 3 times faster with the build machine's full vector width (AVX2,
# AVX-512) than with the x86-64 baseline (SSE2). Values do not change: -ffp-contract=off keeps
# a * b + c two roundings (g++ would otherwise fuse it where FMA exists, so that the same
# formula gives other bits in another loop), the fused multiply-adds the code asks for
# (std::fma, lanes::fma) are rounded once on every processor (in software where it has no
# FMA instruction), and nothing is reassociated. Turn it off for a binary that must run on
# other processors.
add_compile_options($<$<COMPILE_LANGUAGE:CXX>:-ffp-contract=off>)
if(PARTRANS_NATIVE)
  include(CheckCXXCompilerFlag)
  check_cxx_compiler_flag(-march=native PARTRANS_HAS_MARCH_NATIVE)
  if(PARTRANS_HAS_MARCH_NATIVE)
    add_compile_options($<$<COMPILE_LANGUAGE:CXX>:-march=native>)
  endif()
endif()
include(PartransWarnings)

find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(fmt REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(CLI11 REQUIRED)
find_package(muparser REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(VTK 9 REQUIRED COMPONENTS CommonCore CommonDataModel IOXML IOLegacy IOGeometry FiltersCore)

# Core: the method, header-only templates over the dimension; no I/O dependency.
add_library(partrans_core INTERFACE)
add_library(partrans::core ALIAS partrans_core)
target_include_directories(partrans_core INTERFACE
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_compile_features(partrans_core INTERFACE cxx_std_20)
target_link_libraries(partrans_core INTERFACE fmt::fmt OpenMP::OpenMP_CXX)
# Neither errno nor floating-point exception flags are read anywhere: without them, sqrt is an
# instruction and a selection between computed values is a blend, which lets the compiler
# vectorise the kernel loops. Neither option changes a computed value.
target_compile_options(partrans_core INTERFACE $<$<COMPILE_LANGUAGE:CXX>:-fno-math-errno -fno-trapping-math>)
# Built without AVX-512, GCC notes that the 64-byte vectors of lanes.hpp, passed by value,
# have no register convention; they only pass between inline functions of one program.
target_compile_options(partrans_core INTERFACE $<$<CXX_COMPILER_ID:GNU>:-Wno-psabi>)

add_subdirectory(src/core)
add_subdirectory(src/io)
add_subdirectory(src/app)
add_subdirectory(apps)

if(PARTRANS_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
if(PARTRANS_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()

include(GNUInstallDirs)
install(DIRECTORY include/partrans/core DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/partrans)
install(TARGETS partrans_core EXPORT partransTargets)
install(EXPORT partransTargets NAMESPACE partrans:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/partrans)
include(CMakePackageConfigHelpers)
configure_package_config_file(cmake/partransConfig.cmake.in ${PROJECT_BINARY_DIR}/partransConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/partrans)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/partransConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/partransConfig.cmake ${PROJECT_BINARY_DIR}/partransConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/partrans)
