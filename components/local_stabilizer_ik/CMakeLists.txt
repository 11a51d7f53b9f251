# lola_wbik: the algorithms of the local_stabilizer_ik process, without DDS: whole-body
# inverse kinematics (damped least squares, Liegeois null-space redundancy resolution,
# hard joint limits), local stabilization (hybrid force/position control) and the predictive
# stabilizer's modification Delta w (StabilizerModification, its message translators). The node
# (src/node.cpp, src/main.cpp) puts them on the bus.
add_library(lola_wbik
  src/damped_least_squares.cpp
  src/local_stabilizer.cpp
  src/local_stabilizer_ik.cpp
  src/pattern_targets.cpp
  src/stabilizer_messages.cpp
  src/stabilizer_modification.cpp
  src/touchdown_detector.cpp
  src/task_kinematics.cpp
  src/whole_body_ik.cpp)
target_include_directories(lola_wbik PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(lola_wbik PUBLIC lola_model lola_config lola_pattern)
lola_target_warnings(lola_wbik)

# lola_local_stabilizer_ik: the process (src/node.cpp; README.md lists its ports).
add_executable(lola_local_stabilizer_ik src/main.cpp src/node.cpp)
target_link_libraries(lola_local_stabilizer_ik PRIVATE lola_wbik lola_device lola_bus)
target_compile_definitions(lola_local_stabilizer_ik PRIVATE LOLA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
lola_target_warnings(lola_local_stabilizer_ik)
