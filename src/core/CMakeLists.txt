# partrans_projection: Helmholtz-Hodge projection of gridded velocity fields onto discretely
# divergence-free ones (include/partrans/core/correct/projection.hpp). FFTW stays private: the header
# names only partrans and standard types. Built with PARTRANS_WITH_FFTW only.
if(NOT PARTRANS_WITH_FFTW)
  return()
endif()
find_package(PkgConfig REQUIRED)
pkg_check_modules(FFTW3 REQUIRED IMPORTED_TARGET fftw3)

add_library(partrans_projection STATIC projection.cpp)
add_library(partrans::projection ALIAS partrans_projection)
# FFTW is private, but a static library's consumers link it too ($<LINK_ONLY:PkgConfig::FFTW3>
# in the export): partransConfig.cmake makes the same pkg-config target.
target_link_libraries(partrans_projection
  PUBLIC partrans_core
  PRIVATE PkgConfig::FFTW3 $<BUILD_INTERFACE:partrans_build_flags> $<BUILD_INTERFACE:partrans_warnings>
          $<BUILD_INTERFACE:partrans_sanitizers>)
set_target_properties(partrans_projection PROPERTIES POSITION_INDEPENDENT_CODE ON EXPORT_NAME projection)
install(TARGETS partrans_projection EXPORT partransTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
