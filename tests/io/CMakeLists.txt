partrans_test(test_atomic_file LIBS partrans_io GTest::gmock)
# These write files with VTK directly (and read ours back with it), so they link VTK too.
foreach(name test_vtk_reader test_vtk_writer)
  partrans_test(${name} LIBS partrans_io GTest::gmock ${VTK_LIBRARIES})
  vtk_module_autoinit(TARGETS ${name} MODULES ${VTK_LIBRARIES})
endforeach()
partrans_test(test_netcdf LIBS partrans_io GTest::gmock)
target_link_libraries(test_netcdf PRIVATE PkgConfig::NETCDF)  # writes its input files with the C API
partrans_test(test_vtk_field_reader LIBS partrans_io GTest::gmock)
target_link_libraries(test_vtk_field_reader PRIVATE ${VTK_LIBRARIES})  # writes its input files with VTK
vtk_module_autoinit(TARGETS test_vtk_field_reader MODULES ${VTK_LIBRARIES})
partrans_test(test_piv_reader LIBS partrans_io GTest::gmock)
partrans_test(test_units LIBS partrans_io GTest::gmock)
partrans_test(test_velocity_reader LIBS partrans_io GTest::gmock)
# Writes its VTK meshes and grids with VTK, to probe and read them back.
partrans_test(test_format_registry LIBS partrans_io GTest::gmock ${VTK_LIBRARIES})
vtk_module_autoinit(TARGETS test_format_registry MODULES ${VTK_LIBRARIES})
