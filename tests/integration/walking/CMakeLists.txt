# The walking acceptance of the issue "Walking in closed loop": the sim graph (simulator, hal,
# planner, local_stabilizer_ik, recorder, scenario player) through `deploy/compose run`, in
# lockstep and in realtime; and the same controllers in one process (lola_closed_loop).
add_executable(walking_test walking_test.cpp)
target_link_libraries(walking_test PRIVATE lola_test_support GTest::gtest GTest::gtest_main)
target_compile_definitions(walking_test PRIVATE
  LOLA_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  LOLA_BIN_DIR="$<TARGET_FILE_DIR:lola_sim>")
add_dependencies(walking_test lola_sim lola_hal lola_planner lola_local_stabilizer_ik lola_record
                 lola_scenario lola_closed_loop)
lola_target_warnings(walking_test)
# RUN_SERIAL: a graph of six processes at 1 kHz; two of them at once on a 2-core machine
# make the realtime one miss ticks and the lockstep ones slow.
gtest_discover_tests(walking_test PROPERTIES LABELS integration TIMEOUT 400 RUN_SERIAL TRUE
                     ENVIRONMENT "SKIP_DEFAULT_XML_FILE=1")
