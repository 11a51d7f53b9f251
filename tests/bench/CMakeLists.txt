# Google Benchmark: the simulator's cost per simulated millisecond (all physics substeps) and
# its real-time factor. `sim_bench` for the figures (README); ctest runs a short smoke of it.
find_package(benchmark REQUIRED)

add_executable(sim_bench sim_bench.cpp)
target_link_libraries(sim_bench PRIVATE lola_sim_physics benchmark::benchmark)
target_compile_definitions(sim_bench PRIVATE LOLA_ROBOT_DIR="${PROJECT_SOURCE_DIR}/config/robot")
lola_target_warnings(sim_bench)

add_test(NAME sim_bench_smoke COMMAND sim_bench --benchmark_min_time=0.05
                                                --benchmark_repetitions=1)
set_tests_properties(sim_bench_smoke PROPERTIES LABELS bench TIMEOUT 120)
add_subdirectory(ik)
add_subdirectory(mpc)
add_subdirectory(observer)
