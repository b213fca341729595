# Google Benchmark targets. (The kernel's and the cutter's benchmarks are `crosscut bench`,
# which interleaves its runs with LIGGGHTS; see docs/performance.md.)
find_package(benchmark REQUIRED)
add_executable(crosscut_service_bench service_bench.cpp)
target_link_libraries(crosscut_service_bench PRIVATE crosscut_server benchmark::benchmark)

# The machine's streaming bandwidth and peak flop rate, for the kernel's floor estimate
# (docs/performance.md). Built for this CPU whatever the kernel's ISA: it measures the
# hardware, not crosscut.
add_executable(crosscut_machine_floor machine_floor.cpp)
target_compile_options(crosscut_machine_floor PRIVATE -O3 -march=native)
find_package(Threads REQUIRED)
target_link_libraries(crosscut_machine_floor PRIVATE Threads::Threads)
