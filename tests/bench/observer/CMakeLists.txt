# Google Benchmark: one observer step of both directions (the node's per-sample call, target
# <= 5 us) and of one direction's EKF.
add_executable(observer_bench observer_bench.cpp)
target_link_libraries(observer_bench PRIVATE lola_observer benchmark::benchmark)
lola_target_warnings(observer_bench)
add_test(NAME observer_bench_smoke COMMAND observer_bench --benchmark_min_time=0.05 --benchmark_repetitions=1)
set_tests_properties(observer_bench_smoke PROPERTIES LABELS bench TIMEOUT 120)
