cmake_minimum_required(VERSION 3.25)
# VTK's CMake package needs the C language enabled.
project(partrans VERSION 0.1.0 DESCRIPTION "Tracer transport by particles in gridded velocity fields"
        LANGUAGES C CXX)

# Tests and benchmarks only where partrans is the project being built, not when another
# project takes it in with add_subdirectory or FetchContent.
option(PARTRANS_BUILD_TESTS "Build the GoogleTest suite" ${PROJECT_IS_TOP_LEVEL})
option(PARTRANS_BUILD_BENCH "Build the Google Benchmark programs" ${PROJECT_IS_TOP_LEVEL})
option(PARTRANS_WARNINGS_AS_ERRORS "Treat compiler warnings as errors" OFF)
option(PARTRANS_SANITIZE "Build with address and undefined-behaviour sanitizers" OFF)
option(PARTRANS_NATIVE "Optimise for the processor of the build machine (-march=native)" ON)

# The optional parts and the libraries they need. The core (header-only) needs fmt and OpenMP
# only. Turning VTK and NetCDF off turns the I/O library off, and with it the application.
option(PARTRANS_WITH_FFTW "Build partrans_projection (Helmholtz-Hodge projection with FFTW)" ON)
option(PARTRANS_WITH_VTK "Use VTK (needed by partrans_io)" ON)
option(PARTRANS_WITH_NETCDF "Use NetCDF (needed by partrans_io)" ON)
if(PARTRANS_WITH_VTK AND PARTRANS_WITH_NETCDF)
  set(partrans_io_default ON)
else()
  set(partrans_io_default OFF)
endif()
option(PARTRANS_BUILD_IO "Build partrans_io, the VTK and NetCDF readers and writers" ${partrans_io_default})
option(PARTRANS_BUILD_APP "Build partrans_app and the partrans command line (needs partrans_io)" ${PARTRANS_BUILD_IO})
if(PARTRANS_BUILD_IO AND NOT (PARTRANS_WITH_VTK AND PARTRANS_WITH_NETCDF))
  message(FATAL_ERROR "partrans_io needs VTK and NetCDF for now; turn PARTRANS_BUILD_IO off")
endif()
if(PARTRANS_BUILD_APP AND NOT PARTRANS_BUILD_IO)
  message(FATAL_ERROR "partrans_app needs partrans_io; turn PARTRANS_BUILD_APP off")
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

list(APPEND CMAKE_MODULE_PATH ${PROJECT_SOURCE_DIR}/cmake)
include(GNUInstallDirs)
include(FeatureSummary)
include(PartransBuildFlags)
include(PartransWarnings)

find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(fmt REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)  # the small moment systems of the mls reconstruction
# The VTK modules partrans_io uses; the package configuration file asks for the same ones.
set(PARTRANS_VTK_COMPONENTS CommonCore CommonDataModel IOXML IOLegacy IOGeometry FiltersCore)
if(PARTRANS_WITH_FFTW OR PARTRANS_BUILD_IO)
  find_package(PkgConfig REQUIRED)
endif()
if(PARTRANS_BUILD_IO)
  find_package(VTK 9 REQUIRED COMPONENTS ${PARTRANS_VTK_COMPONENTS})
endif()
if(PARTRANS_BUILD_APP)
  find_package(tomlplusplus REQUIRED)
  find_package(CLI11 REQUIRED)
  find_package(muparser REQUIRED)
  find_package(nlohmann_json REQUIRED)
endif()

# Core: the method, header-only templates over the dimension; no I/O dependency. Installed
# and exported as partrans::core; in the build tree it also brings partrans's compile flags.
add_library(partrans_core INTERFACE)
add_library(partrans::core ALIAS partrans_core)
set_target_properties(partrans_core PROPERTIES EXPORT_NAME core)
target_include_directories(partrans_core INTERFACE
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(partrans_core INTERFACE cxx_std_20)
target_link_libraries(partrans_core INTERFACE fmt::fmt OpenMP::OpenMP_CXX Eigen3::Eigen
  $<BUILD_INTERFACE:partrans_build_flags> $<BUILD_INTERFACE:partrans_core_flags>)

add_subdirectory(src/core)
if(PARTRANS_BUILD_IO)
  add_subdirectory(src/io)
endif()
if(PARTRANS_BUILD_APP)
  add_subdirectory(src/app)
  add_subdirectory(apps)
endif()

# The package's components: the libraries built here (the configuration file and the tests).
set(PARTRANS_COMPONENTS core)
if(TARGET partrans_projection)
  list(APPEND PARTRANS_COMPONENTS projection)
endif()
if(TARGET partrans_io)
  list(APPEND PARTRANS_COMPONENTS io)
endif()

if(PARTRANS_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
if(PARTRANS_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()

# The package: find_package(partrans) gives partrans::core, and partrans::projection and
# partrans::io where they were built (cmake/partransConfig.cmake.in).
install(DIRECTORY include/partrans/core DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/partrans)
install(TARGETS partrans_core EXPORT partransTargets)
install(EXPORT partransTargets NAMESPACE partrans:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/partrans)
include(CMakePackageConfigHelpers)
configure_package_config_file(cmake/partransConfig.cmake.in ${PROJECT_BINARY_DIR}/partransConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/partrans)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/partransConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/partransConfig.cmake ${PROJECT_BINARY_DIR}/partransConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/partrans)

add_feature_info(PARTRANS_WITH_FFTW PARTRANS_WITH_FFTW "partrans_projection: Helmholtz-Hodge projection (FFTW)")
add_feature_info(PARTRANS_WITH_VTK PARTRANS_WITH_VTK "VTK for the readers and writers of partrans_io")
add_feature_info(PARTRANS_WITH_NETCDF PARTRANS_WITH_NETCDF "NetCDF for the readers and writers of partrans_io")
add_feature_info(PARTRANS_BUILD_IO PARTRANS_BUILD_IO "partrans_io: velocity readers, VTK and NetCDF writers")
add_feature_info(PARTRANS_BUILD_APP PARTRANS_BUILD_APP "partrans_app and the partrans command line")
add_feature_info(PARTRANS_BUILD_TESTS PARTRANS_BUILD_TESTS "the GoogleTest suite")
add_feature_info(PARTRANS_BUILD_BENCH PARTRANS_BUILD_BENCH "the Google Benchmark programs")
add_feature_info(PARTRANS_NATIVE PARTRANS_NATIVE "-march=native: the build machine's vector width")
if(PROJECT_IS_TOP_LEVEL)
  feature_summary(WHAT ENABLED_FEATURES DISABLED_FEATURES PACKAGES_NOT_FOUND)
endif()
