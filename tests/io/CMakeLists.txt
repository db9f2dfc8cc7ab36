partrans_test(test_atomic_file LIBS partrans_io GTest::gmock)
# These write files with VTK directly (and read ours back with it), so they link VTK too.
foreach(name test_vtk_reader test_vtk_writer)
  partrans_test(${name} LIBS partrans_io GTest::gmock ${VTK_LIBRARIES})
  vtk_module_autoinit(TARGETS ${name} MODULES ${VTK_LIBRARIES})
endforeach()
