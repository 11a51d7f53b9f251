# lola_planner on the bus: the standing plan without a command, answers to commands (once per
# sequence number), and a killed planner that rebuilds the plan its consumers follow.
add_executable(planner_bus_test planner_bus_test.cpp)
target_link_libraries(planner_bus_test PRIVATE lola_bus lola_planner_core lola_test_support GTest::gtest
                      GTest::gtest_main)
target_compile_definitions(planner_bus_test PRIVATE
  LOLA_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  LOLA_PLANNER="$<TARGET_FILE:lola_planner>")
add_dependencies(planner_bus_test lola_planner)
lola_target_warnings(planner_bus_test)
# RUN_SERIAL: the restart case times a rebuild against a ticking bus; a loaded machine makes
# the restart so late that the plans share no pending step.
gtest_discover_tests(planner_bus_test PROPERTIES LABELS integration TIMEOUT 120 RUN_SERIAL TRUE
                     ENVIRONMENT "SKIP_DEFAULT_XML_FILE=1")
