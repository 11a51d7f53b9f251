# lola_hardware_bridge_translators: wire frames <-> DDS device messages (no DDS entities; the
# simulator uses them too when it plays the robot). lola_hardware_bridge: the process.
add_library(lola_hardware_bridge_translators src/translators.cpp)
target_include_directories(lola_hardware_bridge_translators PUBLIC
                           ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(lola_hardware_bridge_translators PUBLIC lola_hardware_protocol lola_msgs)
lola_target_warnings(lola_hardware_bridge_translators)

include(${CMAKE_CURRENT_SOURCE_DIR}/node.cmake OPTIONAL)
