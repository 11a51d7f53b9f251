# lola_mpc: the predictive stabilizer's algorithms (paper section IV), without DDS: the 2-DoF
# prediction model, the conjugate-gradient MPC on discrete-adjoint gradients, the horizon
# built from the walking pattern, and the per-direction stabilizer that runs them every 20 ms.
find_package(Eigen3 3.3 REQUIRED NO_MODULE)

add_library(lola_mpc
  src/horizon_builder.cpp
  src/mpc_solver.cpp
  src/prediction_model.cpp)
target_include_directories(lola_mpc PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(lola_mpc PUBLIC Eigen3::Eigen lola_config lola_pattern)
lola_target_warnings(lola_mpc)
