# lola_wbik: whole-body IK (convergence, tracking, limits, redundancy, damping), local
# stabilization (signs, saturations, distribution, fade), the chained controller (resync,
# config file), the predictive stabilizer's modification (CoM integrator, swing quintics,
# landed-foot hold, fade, message translators), and no allocation per tick.
set(LOLA_IK_TEST_ROBOT_DIR ${PROJECT_SOURCE_DIR}/config/robot)

add_executable(ik_test
  damped_least_squares_test.cpp
  local_stabilizer_ik_test.cpp
  local_stabilizer_test.cpp
  pattern_targets_test.cpp
  placement_feedback_test.cpp
  stabilizer_modification_test.cpp
  touchdown_detector_test.cpp
  whole_body_ik_test.cpp)
target_link_libraries(ik_test PRIVATE lola_wbik GTest::gtest GTest::gtest_main)
target_compile_definitions(ik_test PRIVATE
                           LOLA_ROBOT_DIR="${LOLA_IK_TEST_ROBOT_DIR}"
                           LOLA_CONFIG_DIR="${PROJECT_SOURCE_DIR}/config")
lola_target_warnings(ik_test)
gtest_discover_tests(ik_test TEST_PREFIX "ik." PROPERTIES LABELS unit TIMEOUT 120)

# Own executable: it replaces malloc & co. to count every heap allocation (Eigen's included).
add_executable(ik_no_allocation_test no_allocation_test.cpp stabilizer_modification_no_allocation_test.cpp)
target_link_libraries(ik_no_allocation_test PRIVATE lola_wbik lola_test_allocation_counter GTest::gtest GTest::gtest_main)
target_compile_definitions(ik_no_allocation_test PRIVATE
                           LOLA_ROBOT_DIR="${LOLA_IK_TEST_ROBOT_DIR}")
lola_target_warnings(ik_no_allocation_test)
gtest_discover_tests(ik_no_allocation_test TEST_PREFIX "ik." PROPERTIES LABELS unit TIMEOUT 120)
