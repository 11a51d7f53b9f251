# lola_mpc: the predictive stabilizer's algorithms (paper section IV), without DDS: the 2-DoF
# prediction model, the conjugate-gradient MPC on discrete-adjoint gradients, the horizon
# built from the walking pattern, and the per-direction stabilizer that runs them every 20 ms.
find_package(Eigen3 3.3 REQUIRED NO_MODULE)

add_library(lola_mpc
  src/horizon_builder.cpp
  src/mpc_solver.cpp
  src/nominal_gait.cpp
  src/predictive_stabilizer.cpp
  src/prediction_model.cpp)
target_include_directories(lola_mpc PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
find_package(Threads REQUIRED)
target_link_libraries(lola_mpc PUBLIC Eigen3::Eigen lola_config lola_pattern lola_model PRIVATE Threads::Threads)
lola_target_warnings(lola_mpc)

# lola_mpc_stabilizer: the process (src/node.cpp; README.md lists its ports).
add_executable(lola_mpc_stabilizer src/main.cpp src/node.cpp)
target_link_libraries(lola_mpc_stabilizer PRIVATE lola_mpc lola_model lola_device lola_bus)
target_compile_definitions(lola_mpc_stabilizer PRIVATE LOLA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
lola_target_warnings(lola_mpc_stabilizer)
