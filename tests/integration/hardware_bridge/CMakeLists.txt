# The device swap end to end: hw.yaml vs sim.yaml, and step_in_place over the robot link
# (lola_sim --device udp + lola_hardware_bridge) against the simulator's DDS device topics.
add_executable(hardware_bridge_test hardware_bridge_test.cpp)
target_link_libraries(hardware_bridge_test PRIVATE lola_test_support yaml-cpp GTest::gtest
                      GTest::gtest_main)
target_compile_definitions(hardware_bridge_test PRIVATE
  LOLA_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  LOLA_BIN_DIR="$<TARGET_FILE_DIR:lola_sim>")
add_dependencies(hardware_bridge_test lola_sim lola_hal lola_scenario lola_hardware_bridge)
lola_target_warnings(hardware_bridge_test)
# RUN_SERIAL: each run is the eight-process graph (nine over the bridge) on a 2-core machine.
# Domains 95 (hw), 96 (sim) and 78 (the bridge killed: link ports 2780/2781), tests/CMakeLists.txt.
gtest_discover_tests(hardware_bridge_test TEST_PREFIX "hardware_bridge." PROPERTIES
                     LABELS integration TIMEOUT 600 RUN_SERIAL TRUE
                     ENVIRONMENT "SKIP_DEFAULT_XML_FILE=1")
