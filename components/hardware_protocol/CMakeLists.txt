# lola_hardware_protocol: the robot link's wire protocol (docs/hardware_protocol.md): STATE
# and COMMAND frames, their little-endian encoding with CRC-32, and the receive side's
# sequence tracking. No DDS, no sockets, no allocation.
set(LOLA_HARDWARE_PROTOCOL_SOURCES
  ${CMAKE_CURRENT_SOURCE_DIR}/src/crc32.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/frames.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/link.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/sequence_tracker.cpp)
# The sources and include directory again for a sanitized copy (tests/unit/hardware_protocol).
set(LOLA_HARDWARE_PROTOCOL_SOURCES ${LOLA_HARDWARE_PROTOCOL_SOURCES} PARENT_SCOPE)
set(LOLA_HARDWARE_PROTOCOL_INCLUDE_DIR ${CMAKE_CURRENT_SOURCE_DIR}/include PARENT_SCOPE)

add_library(lola_hardware_protocol ${LOLA_HARDWARE_PROTOCOL_SOURCES})
target_include_directories(lola_hardware_protocol PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
lola_target_warnings(lola_hardware_protocol)

# lola_hardware_udp: the link's UDP endpoint (POSIX sockets, non-blocking, fault injection for
# tests). Apart from lola_hardware_protocol, which stays socket-free.
add_library(lola_hardware_udp src/udp_endpoint.cpp)
target_include_directories(lola_hardware_udp PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(lola_hardware_udp PUBLIC lola_hardware_protocol lola_config)
lola_target_warnings(lola_hardware_udp)
