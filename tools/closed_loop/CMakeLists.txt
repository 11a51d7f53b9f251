# lola_closed_loop: planner, local_stabilizer_ik, the hal's sensor conversion and the
# simulated robot in one process without the bus (src/main.cpp says what it is for).
add_executable(lola_closed_loop src/main.cpp src/model_identification.cpp)
target_include_directories(lola_closed_loop PRIVATE ${PROJECT_SOURCE_DIR}/tools/scenario/src)
target_link_libraries(lola_closed_loop PRIVATE lola_planner_core lola_wbik lola_hal_core
                      lola_sim_physics lola_bus lola_mpc lola_observer)
target_compile_definitions(lola_closed_loop PRIVATE LOLA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
lola_target_warnings(lola_closed_loop)
