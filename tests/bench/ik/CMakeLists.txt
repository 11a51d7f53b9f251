# lola_wbik per-tick cost: the chained local stabilizer and whole-body IK (the 1 kHz call of
# the local_stabilizer_ik node, target: median <= 100 us), and its parts.
find_package(benchmark REQUIRED)

add_executable(ik_bench ik_bench.cpp)
target_include_directories(ik_bench PRIVATE ${PROJECT_SOURCE_DIR}/tests/unit/ik)
target_link_libraries(ik_bench PRIVATE lola_wbik benchmark::benchmark)
target_compile_definitions(ik_bench PRIVATE LOLA_ROBOT_DIR="${PROJECT_SOURCE_DIR}/config/robot")
lola_target_warnings(ik_bench)

add_test(NAME ik_bench_smoke COMMAND ik_bench --benchmark_min_time=0.05)
set_tests_properties(ik_bench_smoke PROPERTIES LABELS bench TIMEOUT 120)
