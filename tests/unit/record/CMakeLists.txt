# lola_record_core: the CSV writer (header, column order, number format, byte-identical output)
# and the row assembly (join on ticks, release rule, duplicates, resets); the stabilizer.csv
# writer (columns, u grids, read-back).
add_executable(record_test record_writer_test.cpp row_assembler_test.cpp stabilizer_writer_test.cpp)
target_link_libraries(record_test PRIVATE lola_record_core lola_test_support GTest::gtest GTest::gtest_main)
lola_target_warnings(record_test)
gtest_discover_tests(record_test TEST_PREFIX "record." PROPERTIES LABELS unit TIMEOUT 60)
