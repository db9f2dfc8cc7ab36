partrans_test(test_case_file LIBS partrans_app GTest::gmock)
partrans_test(test_run_case LIBS partrans_app GTest::gmock)
partrans_test(test_cli LIBS GTest::gmock)
add_dependencies(test_cli partrans)
