set(LOLA_TEST_QOS_FILE ${PROJECT_SOURCE_DIR}/config/qos/lola_qos.xml)

add_executable(bus_test qos_profile_test.cpp endpoints_test.cpp)
target_link_libraries(bus_test PRIVATE lola_bus GTest::gtest GTest::gtest_main)
target_compile_definitions(bus_test PRIVATE LOLA_QOS_FILE="${LOLA_TEST_QOS_FILE}")
lola_target_warnings(bus_test)
# One ctest test per case, each on its own DDS domain (see the domain ids in the sources).
gtest_discover_tests(bus_test PROPERTIES LABELS unit TIMEOUT 60
                     ENVIRONMENT "SKIP_DEFAULT_XML_FILE=1")

add_executable(command_line_test command_line_test.cpp)
target_link_libraries(command_line_test PRIVATE lola_bus GTest::gtest GTest::gtest_main)
lola_target_warnings(command_line_test)
gtest_discover_tests(command_line_test PROPERTIES LABELS unit TIMEOUT 30)

add_executable(latency_stats_test latency_stats_test.cpp)
target_include_directories(latency_stats_test PRIVATE ${PROJECT_SOURCE_DIR}/tools/bus_probe/src)
target_link_libraries(latency_stats_test PRIVATE GTest::gtest GTest::gtest_main)
lola_target_warnings(latency_stats_test)
gtest_discover_tests(latency_stats_test PROPERTIES LABELS unit TIMEOUT 30)
