add_executable(scenario_run_test scenario_run_test.cpp)
target_link_libraries(scenario_run_test PRIVATE lola_test_support GTest::gtest GTest::gtest_main)
target_compile_definitions(scenario_run_test PRIVATE
  LOLA_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  LOLA_BIN_DIR="$<TARGET_FILE_DIR:lola_sim>")
add_dependencies(scenario_run_test lola_sim lola_hal lola_scenario)
lola_target_warnings(scenario_run_test)
# RUN_SERIAL: each runs the six-process sim graph; beside other tests on a 2-core machine
# the scenario player fell more than its 2 s of truth history behind (samples_missed).
gtest_discover_tests(scenario_run_test PROPERTIES LABELS integration TIMEOUT 300 RUN_SERIAL TRUE
                     ENVIRONMENT "SKIP_DEFAULT_XML_FILE=1")
