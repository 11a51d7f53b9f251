# lola_scenario's measurements (header-only, no DDS): the metrics of a run from the
# simulator's truth, the success criteria and metrics.json, and the planned touchdowns.
add_executable(scenario_test scenario_metrics_test.cpp)
target_include_directories(scenario_test PRIVATE ${PROJECT_SOURCE_DIR}/tools/scenario/src)
target_link_libraries(scenario_test PRIVATE lola_pattern lola_config GTest::gtest GTest::gtest_main
                      Eigen3::Eigen)
lola_target_warnings(scenario_test)
gtest_discover_tests(scenario_test TEST_PREFIX "scenario." PROPERTIES LABELS unit TIMEOUT 60)
