# lola_observer: the observer's algorithms (paper section IV-A, IV-D), without DDS: the EKF of
# one direction on lola_mpc's prediction model with a disturbance state, both directions for
# the robot (plan sample + sensors in, estimates out), and the model's mass properties from
# the robot model.
add_library(lola_observer
  src/biped_observer.cpp
  src/inclination_observer.cpp
  src/robot_parameters.cpp)
target_include_directories(lola_observer PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(lola_observer PUBLIC lola_mpc lola_pattern lola_model lola_config)
lola_target_warnings(lola_observer)

# lola_observer_node: the process (src/node.cpp; README.md lists its ports). The executable is
# named lola_observer like the other processes (lola_hal, lola_planner, ...).
add_executable(lola_observer_node src/main.cpp src/node.cpp)
set_target_properties(lola_observer_node PROPERTIES OUTPUT_NAME lola_observer)
target_link_libraries(lola_observer_node PRIVATE lola_observer lola_device lola_bus)
target_compile_definitions(lola_observer_node PRIVATE LOLA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
lola_target_warnings(lola_observer_node)
