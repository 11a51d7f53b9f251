# lola_sim_physics: the simulated robot (Bullet btMultiBody in double precision, drives,
# compliant soles, terrain, sensors, pushes, truth). No DDS: node.cmake puts it on the bus.
find_package(PkgConfig REQUIRED)
# Debian's libbullet-dev ships the double-precision build as bullet-float64; its Cflags carry
# -DBT_USE_DOUBLE_PRECISION, which every file including a Bullet header must see. GLOBAL: the
# tests of the multibody builder (tests/unit/sim) include Bullet headers too.
pkg_check_modules(BULLET64 REQUIRED IMPORTED_TARGET GLOBAL bullet-float64)

add_library(lola_sim_physics
  src/ground_contact.cpp
  src/joint_drives.cpp
  src/multibody.cpp
  src/robot_simulation.cpp
  src/sensors.cpp
  src/terrain.cpp)
target_include_directories(lola_sim_physics PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
# Bullet's headers only appear in src/, so Bullet is private; it is imported, hence SYSTEM.
target_link_libraries(lola_sim_physics PUBLIC lola_model PRIVATE PkgConfig::BULLET64)
lola_target_warnings(lola_sim_physics)

include(${CMAKE_CURRENT_SOURCE_DIR}/node.cmake OPTIONAL)
