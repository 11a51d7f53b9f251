# The fault-injection suite (issue "Reliability and security", tests/fault/README.md):
# lola_fault_monitor records control/joint_command, device/command and health of a running
# graph; fault_injection_test runs `deploy/compose faults --quick` (SIGKILL and SIGSTOP/SIGCONT
# of the components in realtime, deploy/launcher/faults.py) and checks its faults.json.
add_executable(lola_fault_monitor fault_injection_monitor.cpp)
target_link_libraries(lola_fault_monitor PRIVATE lola_bus)
lola_target_warnings(lola_fault_monitor)

# Domain 85. RUN_SERIAL: three realtime runs of the nine-process graph (about 2 min).
add_executable(fault_injection_test fault_injection_test.cpp)
target_link_libraries(fault_injection_test PRIVATE lola_test_support GTest::gtest GTest::gtest_main)
target_compile_definitions(fault_injection_test PRIVATE
  LOLA_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  LOLA_BIN_DIR="$<TARGET_FILE_DIR:lola_sim>")
add_dependencies(fault_injection_test lola_fault_monitor lola_sim lola_hal lola_planner
                 lola_local_stabilizer_ik lola_record lola_scenario lola_observer
                 lola_mpc_stabilizer lola_model_cli)
lola_target_warnings(fault_injection_test)
gtest_discover_tests(fault_injection_test PROPERTIES LABELS integration TIMEOUT 480 RUN_SERIAL TRUE
                     ENVIRONMENT "SKIP_DEFAULT_XML_FILE=1")
