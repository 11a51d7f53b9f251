# lola_planner_core: the LIPM solution, footstep limits and the walking frame; the gaits end to
# end as a consumer follows them (step in place, walk, turn, sideways, explicit footsteps),
# sampled every ms: ZMP inside the support polygon, feet apart, swing profiles, C2 channels
# and continuous revision switches; re-plans and re-anchoring; determinism and replay.
add_executable(planner_test
  footsteps_test.cpp
  gait_test.cpp
  lipm_test.cpp
  replan_test.cpp)
target_link_libraries(planner_test PRIVATE lola_planner_core GTest::gtest GTest::gtest_main)
target_compile_definitions(planner_test PRIVATE LOLA_ROBOT_DIR="${PROJECT_SOURCE_DIR}/config/robot")
lola_target_warnings(planner_test)
gtest_discover_tests(planner_test TEST_PREFIX "planner." PROPERTIES LABELS unit TIMEOUT 60)
