# lola_sim: the simulator process (included by simulator/CMakeLists.txt).
add_executable(lola_sim src/main.cpp src/node.cpp src/translators.cpp)
target_link_libraries(lola_sim PRIVATE lola_sim_physics lola_device lola_bus lola_hardware_udp
                      lola_hardware_bridge_translators)
target_compile_definitions(lola_sim PRIVATE LOLA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
lola_target_warnings(lola_sim)
