# hal: library lola_hal (checks and conversions, no DDS) and the process lola_hal.
add_library(lola_hal_core src/sensor_conversion.cpp src/command_gate.cpp)
target_include_directories(lola_hal_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(lola_hal_core PUBLIC lola_device lola_model)
lola_target_warnings(lola_hal_core)

add_executable(lola_hal src/main.cpp src/node.cpp)
target_link_libraries(lola_hal PRIVATE lola_hal_core lola_bus)
target_compile_definitions(lola_hal PRIVATE LOLA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
lola_target_warnings(lola_hal)
