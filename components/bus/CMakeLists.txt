# lola_bus: Fast DDS participant, QoS profiles, typed endpoints, node skeleton.
add_library(lola_bus
  src/command_line.cpp
  src/listeners.cpp
  src/log.cpp
  src/node.cpp
  src/participant.cpp
  src/qos_check.cpp
  src/security.cpp
  src/status.cpp)
target_include_directories(lola_bus PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
find_package(tinyxml2 REQUIRED)  # the QoS file's lines in errors (qos_check.cpp); Fast DDS's own XML parser
target_link_libraries(lola_bus PUBLIC lola_msgs lola_config fastrtps fastcdr Threads::Threads)
target_link_libraries(lola_bus PRIVATE tinyxml2::tinyxml2)
target_compile_definitions(lola_bus PRIVATE
  LOLA_DEFAULT_QOS_FILE="${PROJECT_SOURCE_DIR}/config/qos/lola_qos.xml")
lola_target_warnings(lola_bus)
