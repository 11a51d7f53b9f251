# Google Benchmark: one 0.8 s prediction (267 Euler steps) and one full solve per direction
# (3 CG iterations with line search), the paper's 40 us and < 3.5 ms on an i7-4770, and the
# whole 20 ms cycle of the mpc_stabilizer (both directions with the horizon from the plan).
add_executable(mpc_bench mpc_bench.cpp)
target_link_libraries(mpc_bench PRIVATE lola_mpc lola_planner_core benchmark::benchmark)
target_compile_definitions(mpc_bench PRIVATE LOLA_ROBOT_DIR="${PROJECT_SOURCE_DIR}/config/robot"
                           LOLA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_include_directories(mpc_bench PRIVATE ${PROJECT_SOURCE_DIR}/tests/unit/mpc)
lola_target_warnings(mpc_bench)
add_test(NAME mpc_bench_smoke COMMAND mpc_bench --benchmark_min_time=0.05 --benchmark_repetitions=1)
set_tests_properties(mpc_bench_smoke PROPERTIES LABELS bench TIMEOUT 120)
