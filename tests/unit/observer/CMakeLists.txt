# lola_observer: the EKF's Jacobians against finite differences, initialization, validity and
# non-finite input, the frame convention and its changes, the filter against the prediction
# model as the truth (push, constant torque), the config file; no allocation per tick; and
# against the simulator's truth (closed loop in one process: physics, hal conversion,
# planner, local stabilizer + IK, observer) through pushes while stepping in place.
add_executable(observer_test inclination_observer_test.cpp biped_observer_test.cpp)
target_link_libraries(observer_test PRIVATE lola_observer GTest::gtest GTest::gtest_main)
target_compile_definitions(observer_test PRIVATE
                           LOLA_ROBOT_DIR="${PROJECT_SOURCE_DIR}/config/robot"
                           LOLA_CONFIG_DIR="${PROJECT_SOURCE_DIR}/config")
lola_target_warnings(observer_test)
gtest_discover_tests(observer_test TEST_PREFIX "observer." PROPERTIES LABELS unit TIMEOUT 120)

# Own executable: it replaces malloc & co. to count every heap allocation (Eigen's included).
add_executable(observer_no_allocation_test no_allocation_test.cpp)
target_link_libraries(observer_no_allocation_test PRIVATE lola_observer lola_test_allocation_counter
                      GTest::gtest GTest::gtest_main)
lola_target_warnings(observer_no_allocation_test)
gtest_discover_tests(observer_no_allocation_test TEST_PREFIX "observer." PROPERTIES LABELS unit TIMEOUT 120)

# Against the simulator's truth: a few seconds of physics at ~20x real time.
add_executable(observer_sim_test sim_truth_test.cpp)
target_include_directories(observer_sim_test PRIVATE ${PROJECT_SOURCE_DIR}/tools/closed_loop/src)
target_link_libraries(observer_sim_test PRIVATE lola_observer lola_sim_physics lola_hal_core lola_planner_core
                      lola_wbik GTest::gtest GTest::gtest_main)
target_compile_definitions(observer_sim_test PRIVATE
                           LOLA_ROBOT_DIR="${PROJECT_SOURCE_DIR}/config/robot"
                           LOLA_CONFIG_DIR="${PROJECT_SOURCE_DIR}/config")
lola_target_warnings(observer_sim_test)
gtest_discover_tests(observer_sim_test TEST_PREFIX "observer." PROPERTIES LABELS unit TIMEOUT 300)

# The process: command line and config errors, and on the bus (domain 144, next to
# integration/sim's 143) one estimate per sensor sample.
if(TARGET lola_observer_node AND TARGET lola_test_support)
  add_executable(observer_node_test observer_node_test.cpp)
  target_link_libraries(observer_node_test PRIVATE lola_bus lola_observer lola_planner_core lola_test_support GTest::gtest
                        GTest::gtest_main)
  target_compile_definitions(observer_node_test PRIVATE
    LOLA_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    LOLA_OBSERVER="$<TARGET_FILE:lola_observer_node>")
  add_dependencies(observer_node_test lola_observer_node)
  lola_target_warnings(observer_node_test)
  gtest_discover_tests(observer_node_test TEST_PREFIX "observer." PROPERTIES LABELS integration TIMEOUT 120
                       ENVIRONMENT "SKIP_DEFAULT_XML_FILE=1")
endif()
