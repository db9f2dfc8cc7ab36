# partrans_io: VTK readers and writers and atomic file output. VTK stays private: the public
# headers in include/partrans/io/ name only partrans and standard types.
# NetCDF (C library) through pkg-config: Debian's libnetcdf-dev ships no CMake package.
# GLOBAL: tests/io links the imported target too (its tests write files with the C API).
find_package(PkgConfig REQUIRED)
pkg_check_modules(NETCDF REQUIRED IMPORTED_TARGET GLOBAL netcdf)
add_library(partrans_io STATIC
  atomic_file.cpp
  format_registry.cpp
  netcdf_reader.cpp
  piv_reader.cpp
  piv/column_rows.cpp
  piv/csv_table.cpp
  piv/davis_txt.cpp
  piv/named_columns.cpp
  piv/openpiv_txt.cpp
  piv/pivlab_txt.cpp
  piv/point_grid.cpp
  piv/text_file.cpp
  piv/tsi_vec.cpp
  units.cpp
  velocity_reader.cpp
  vtk_field_reader.cpp
  vtk_reader.cpp
  vtk_resample.cpp
  vtk_writer.cpp
  detail/file_checks.cpp
  detail/netcdf_call.cpp
  detail/read_counts.cpp
  detail/vtk_messages.cpp
  detail/vtk_xml_header.cpp)
add_library(partrans::io ALIAS partrans_io)
target_include_directories(partrans_io PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(partrans_io
  PUBLIC partrans_core
  PRIVATE ${VTK_LIBRARIES} $<BUILD_INTERFACE:partrans_build_flags> $<BUILD_INTERFACE:partrans_warnings>
          $<BUILD_INTERFACE:partrans_sanitizers>)
target_link_libraries(partrans_io PRIVATE PkgConfig::NETCDF)
set_target_properties(partrans_io PROPERTIES POSITION_INDEPENDENT_CODE ON EXPORT_NAME io)
vtk_module_autoinit(TARGETS partrans_io MODULES ${VTK_LIBRARIES})
# Installed as partrans::io. VTK and NetCDF are private, but a static library's consumers link
# them too ($<LINK_ONLY:...> in the export): partransConfig.cmake finds the same VTK modules
# and makes the same pkg-config target for NetCDF.
install(TARGETS partrans_io EXPORT partransTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY ${PROJECT_SOURCE_DIR}/include/partrans/io DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/partrans)
