add_executable(sim_bus_test sim_bus_test.cpp)
# Only the bus and the robot description: the simulator is reached through DDS alone.
target_link_libraries(sim_bus_test PRIVATE lola_bus lola_model lola_test_support GTest::gtest GTest::gtest_main)
target_compile_definitions(sim_bus_test PRIVATE
  LOLA_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  LOLA_SIM="$<TARGET_FILE:lola_sim>"
  LOLA_BIN_DIR="$<TARGET_FILE_DIR:lola_sim>")
add_dependencies(sim_bus_test lola_sim)
lola_target_warnings(sim_bus_test)
# RUN_SERIAL: one case gates the realtime rate (1 kHz within 10%), which a parallel build or
# test on the 2 cores would drag below.
gtest_discover_tests(sim_bus_test PROPERTIES LABELS integration TIMEOUT 120 RUN_SERIAL TRUE
                     ENVIRONMENT "SKIP_DEFAULT_XML_FILE=1")
