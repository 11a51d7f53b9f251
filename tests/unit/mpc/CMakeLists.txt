# lola_mpc: the prediction model's partials and the discrete adjoint against central finite
# differences, and the conjugate-gradient solver's guarantees (monotone cost, bounds, warm
# start, convergence).
add_executable(mpc_test prediction_model_test.cpp mpc_solver_test.cpp)
target_link_libraries(mpc_test PRIVATE lola_mpc GTest::gtest GTest::gtest_main)
lola_target_warnings(mpc_test)
gtest_discover_tests(mpc_test TEST_PREFIX "mpc." PROPERTIES LABELS unit TIMEOUT 120)
