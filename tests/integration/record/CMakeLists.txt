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
