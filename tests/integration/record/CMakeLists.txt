# lola_record as a process on domain 7, fed by the test: READY, one row per truth tick joined
# with its own sensors, a repeated tick ignored, SIGINT -> exit 0 with the complete file; and
# its command-line and file errors.
if(NOT TARGET lola_record)
  return()
endif()
add_executable(record_bus_test record_bus_test.cpp)
target_link_libraries(record_bus_test PRIVATE lola_bus lola_record_core lola_test_support
                      GTest::gtest GTest::gtest_main)
target_compile_definitions(record_bus_test PRIVATE
  LOLA_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  LOLA_RECORD="$<TARGET_FILE:lola_record>")
add_dependencies(record_bus_test lola_record)
lola_target_warnings(record_bus_test)
gtest_discover_tests(record_bus_test TEST_PREFIX "record." PROPERTIES LABELS integration
                     TIMEOUT 60 RUN_SERIAL TRUE ENVIRONMENT "SKIP_DEFAULT_XML_FILE=1")

# Recording without loss (issue 7), domain 79: a SIGKILLed recorder leaves whole rows up to its
# last flush (lola_sim alone in realtime + lola_record), and a 60 s realtime compose run keeps
# every truth tick in record.csv and log.csv. RUN_SERIAL like the other realtime tests: a second
# graph on the 2-core machine would make the consumers lag (the thing measured here).
add_executable(record_loss_test record_loss_test.cpp)
target_link_libraries(record_loss_test PRIVATE lola_bus lola_record_core lola_test_support
                      GTest::gtest GTest::gtest_main)
target_compile_definitions(record_loss_test PRIVATE
  LOLA_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  LOLA_BIN_DIR="$<TARGET_FILE_DIR:lola_sim>"
  LOLA_SIM="$<TARGET_FILE:lola_sim>"
  LOLA_RECORD="$<TARGET_FILE:lola_record>")
add_dependencies(record_loss_test lola_sim lola_hal lola_planner lola_observer_node lola_mpc_stabilizer
                 lola_local_stabilizer_ik lola_record lola_scenario)
lola_target_warnings(record_loss_test)
gtest_discover_tests(record_loss_test TEST_PREFIX "record." PROPERTIES LABELS integration
                     TIMEOUT 330 RUN_SERIAL TRUE ENVIRONMENT "SKIP_DEFAULT_XML_FILE=1")
