# lola_model: kinematics against hand-computed and finite-difference values, the LOLA robot's
# figures, the loading errors, no allocation per tick, and the lola_model CLI's JSON.
set(LOLA_TEST_ROBOT_DIR ${PROJECT_SOURCE_DIR}/config/robot)

add_executable(model_test kinematics_test.cpp lola_robot_test.cpp loading_errors_test.cpp)
target_link_libraries(model_test PRIVATE lola_model lola_test_support GTest::gtest
                      GTest::gtest_main)
target_compile_definitions(model_test PRIVATE LOLA_ROBOT_DIR="${LOLA_TEST_ROBOT_DIR}")
lola_target_warnings(model_test)
gtest_discover_tests(model_test TEST_PREFIX "model." PROPERTIES LABELS unit TIMEOUT 60)

# Own executable: it replaces malloc & co. to count every heap allocation (Eigen's included).
add_executable(model_no_allocation_test no_allocation_test.cpp)
target_link_libraries(model_no_allocation_test PRIVATE lola_model lola_test_allocation_counter GTest::gtest GTest::gtest_main)
target_compile_definitions(model_no_allocation_test PRIVATE
                           LOLA_ROBOT_DIR="${LOLA_TEST_ROBOT_DIR}")
lola_target_warnings(model_no_allocation_test)
gtest_discover_tests(model_no_allocation_test TEST_PREFIX "model." PROPERTIES LABELS unit TIMEOUT 60)

add_executable(model_cli_test cli_test.cpp)
target_link_libraries(model_cli_test PRIVATE lola_model lola_test_support GTest::gtest
                      GTest::gtest_main)
target_compile_definitions(model_cli_test PRIVATE
                           LOLA_ROBOT_DIR="${LOLA_TEST_ROBOT_DIR}"
                           LOLA_MODEL_CLI="$<TARGET_FILE:lola_model_cli>")
add_dependencies(model_cli_test lola_model_cli)
lola_target_warnings(model_cli_test)
gtest_discover_tests(model_cli_test TEST_PREFIX "model." PROPERTIES LABELS unit TIMEOUT 60)
