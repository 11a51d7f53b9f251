# lola_config: config structs <-> YAML with errors naming file, line and key. No DDS.
add_library(lola_config src/config.cpp)
target_include_directories(lola_config PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(lola_config PUBLIC yaml-cpp)
lola_target_warnings(lola_config)
