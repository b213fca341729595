# Google Benchmark targets. (The kernel's and the cutter's benchmarks are `crosscut bench`,
# which interleaves its runs with LIGGGHTS; see docs/performance.md.)
find_package(benchmark REQUIRED)
add_executable(crosscut_service_bench service_bench.cpp)
target_link_libraries(crosscut_service_bench PRIVATE crosscut_server benchmark::benchmark)
