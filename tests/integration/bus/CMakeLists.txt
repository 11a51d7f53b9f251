foreach(test_name liveliness_test node_cli_test)
  add_executable(${test_name} ${test_name}.cpp)
  target_link_libraries(${test_name} PRIVATE lola_bus lola_test_support GTest::gtest GTest::gtest_main)
  target_compile_definitions(${test_name} PRIVATE
    LOLA_QOS_FILE="${PROJECT_SOURCE_DIR}/config/qos/lola_qos.xml"
    LOLA_PROBE="$<TARGET_FILE:lola_bus_probe>")
  add_dependencies(${test_name} lola_bus_probe)
  lola_target_warnings(${test_name})
  gtest_discover_tests(${test_name} PROPERTIES LABELS integration TIMEOUT 90
                       ENVIRONMENT "SKIP_DEFAULT_XML_FILE=1")
endforeach()
