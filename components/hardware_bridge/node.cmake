# lola_hardware_bridge: the process (included by components/hardware_bridge/CMakeLists.txt).
add_executable(lola_hardware_bridge src/main.cpp src/node.cpp)
target_link_libraries(lola_hardware_bridge PRIVATE lola_hardware_bridge_translators
                      lola_hardware_udp lola_bus)
lola_target_warnings(lola_hardware_bridge)
