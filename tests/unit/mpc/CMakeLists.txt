# lola_mpc: the prediction model's partials and the discrete adjoint against central finite
# differences, and the conjugate-gradient solver's guarantees (monotone cost, bounds, warm
# start, convergence).
add_executable(mpc_test prediction_model_test.cpp mpc_solver_test.cpp)
target_link_libraries(mpc_test PRIVATE lola_mpc GTest::gtest GTest::gtest_main)
lola_target_warnings(mpc_test)
gtest_discover_tests(mpc_test TEST_PREFIX "mpc." PROPERTIES LABELS unit TIMEOUT 120)

# PredictiveStabilizer on the planner's stepping in place with the config's parameters: the
# step modified and its bounds, the modes, the freeze, the reaction's direction, no allocation.
add_executable(predictive_stabilizer_test predictive_stabilizer_test.cpp)
target_link_libraries(predictive_stabilizer_test PRIVATE lola_mpc lola_planner_core
                      lola_test_allocation_counter GTest::gtest GTest::gtest_main)
target_compile_definitions(predictive_stabilizer_test PRIVATE
                           LOLA_ROBOT_DIR="${PROJECT_SOURCE_DIR}/config/robot"
                           LOLA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
lola_target_warnings(predictive_stabilizer_test)
gtest_discover_tests(predictive_stabilizer_test TEST_PREFIX "mpc." PROPERTIES LABELS unit TIMEOUT 60)
