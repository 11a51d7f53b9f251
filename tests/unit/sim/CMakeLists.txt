# lola_sim_physics: the simulated robot's physics (standing, falling, sensors, momentum,
# drives, contacts, terrain, the Bullet builder), determinism, and no allocation per tick.
set(LOLA_SIM_TEST_ROBOT_DIR ${PROJECT_SOURCE_DIR}/config/robot)

add_executable(sim_physics_test
  drives_test.cpp
  momentum_test.cpp
  multibody_test.cpp
  sensors_test.cpp
  simulation_test.cpp
  standing_test.cpp
  terrain_test.cpp)
# The builder and terrain tests reach into simulator/src (and so into Bullet's headers).
target_include_directories(sim_physics_test PRIVATE ${PROJECT_SOURCE_DIR}/simulator/src)
target_link_libraries(sim_physics_test PRIVATE lola_sim_physics PkgConfig::BULLET64 GTest::gtest
                      GTest::gtest_main)
target_compile_definitions(sim_physics_test PRIVATE LOLA_ROBOT_DIR="${LOLA_SIM_TEST_ROBOT_DIR}"
                           LOLA_SIM_CONFIG="${PROJECT_SOURCE_DIR}/config/lola_sim.yaml")
lola_target_warnings(sim_physics_test)
gtest_discover_tests(sim_physics_test PROPERTIES LABELS unit TIMEOUT 120)

# Own executable: it replaces malloc & co. to count every heap allocation (Eigen's and
# Bullet's included).
add_executable(sim_no_allocation_test no_allocation_test.cpp)
target_link_libraries(sim_no_allocation_test PRIVATE lola_sim_physics lola_test_allocation_counter GTest::gtest
                      GTest::gtest_main)
target_compile_definitions(sim_no_allocation_test PRIVATE
                           LOLA_ROBOT_DIR="${LOLA_SIM_TEST_ROBOT_DIR}")
lola_target_warnings(sim_no_allocation_test)
gtest_discover_tests(sim_no_allocation_test PROPERTIES LABELS unit TIMEOUT 120)
