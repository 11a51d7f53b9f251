add_executable(lola_bus_probe src/main.cpp)
target_link_libraries(lola_bus_probe PRIVATE lola_bus)
lola_target_warnings(lola_bus_probe)
