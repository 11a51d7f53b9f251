add_executable(hal_bus_test hal_bus_test.cpp)
target_link_libraries(hal_bus_test PRIVATE lola_bus lola_model lola_test_support GTest::gtest GTest::gtest_main)
target_compile_definitions(hal_bus_test PRIVATE
  LOLA_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  LOLA_HAL="$<TARGET_FILE:lola_hal>")
add_dependencies(hal_bus_test lola_hal)
lola_target_warnings(hal_bus_test)
gtest_discover_tests(hal_bus_test PROPERTIES LABELS integration TIMEOUT 120
                     ENVIRONMENT "SKIP_DEFAULT_XML_FILE=1")
