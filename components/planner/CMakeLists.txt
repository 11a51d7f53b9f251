# lola_planner_core: the walking pattern planner (footsteps, LIPM CoM, swing feet, re-planning),
# no DDS; and lola_planner, the process that puts it on the bus.
find_package(Eigen3 3.3 REQUIRED NO_MODULE)

add_library(lola_planner_core
  src/footsteps.cpp
  src/geometry.cpp
  src/lipm.cpp
  src/planner.cpp
  src/robot_stance.cpp)
target_include_directories(lola_planner_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(lola_planner_core PUBLIC lola_pattern lola_model lola_config Eigen3::Eigen)
lola_target_warnings(lola_planner_core)

# lola_planner: the planner on the bus (src/node.cpp; README.md lists its ports).
add_executable(lola_planner src/main.cpp src/node.cpp)
target_link_libraries(lola_planner PRIVATE lola_planner_core lola_bus lola_device)
target_compile_definitions(lola_planner PRIVATE LOLA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
lola_target_warnings(lola_planner)
