# One test executable per core header.
partrans_test(test_smoke LIBS partrans_core)
partrans_test(test_kernels LIBS partrans_core)
partrans_test(test_grid LIBS partrans_core GTest::gmock)
partrans_test(test_interpolation LIBS partrans_core)
