# lola_device: what every device-side process (simulator, hardware bridge, hal) checks on
# joint commands, and its command watchdog; what consumers of device/state and sensors check
# on a sample (TickSequence, sensor_state_problem). No DDS.
add_library(lola_device src/command_check.cpp src/robot_loading.cpp src/sensor_state_check.cpp)
target_include_directories(lola_device PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(lola_device PUBLIC lola_model lola_config lola_msgs)
lola_target_warnings(lola_device)
