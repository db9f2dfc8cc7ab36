partrans_test(test_smoke LIBS partrans_core)
