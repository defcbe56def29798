add_executable(proprio_bench bench_core.cpp)
target_link_libraries(proprio_bench PRIVATE proprio::core benchmark::benchmark benchmark::benchmark_main)
add_executable(proprio_bench_sim bench_sim.cpp)
target_link_libraries(proprio_bench_sim PRIVATE proprio::core benchmark::benchmark benchmark::benchmark_main)
