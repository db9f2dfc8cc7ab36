# partrans_projection: Helmholtz-Hodge projection of gridded velocity fields onto discretely
# divergence-free ones (include/partrans/core/correct/projection.hpp). FFTW stays private: the header
# names only partrans and standard types.
find_package(PkgConfig REQUIRED)
pkg_check_modules(FFTW3 REQUIRED IMPORTED_TARGET fftw3)

add_library(partrans_projection STATIC projection.cpp)
add_library(partrans::projection ALIAS partrans_projection)
target_link_libraries(partrans_projection
  PUBLIC partrans_core
  PRIVATE PkgConfig::FFTW3 $<BUILD_INTERFACE:partrans_warnings> $<BUILD_INTERFACE:partrans_sanitizers>)
set_target_properties(partrans_projection PROPERTIES POSITION_INDEPENDENT_CODE ON)
