add_executable(config_test config_test.cpp)
target_link_libraries(config_test PRIVATE lola_config GTest::gtest GTest::gtest_main)
lola_target_warnings(config_test)
gtest_discover_tests(config_test PROPERTIES LABELS unit TIMEOUT 30)
