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

# Randomized kills, restarts and zombies against real server and worker processes
# (docs/reliability.md): build/bench/crosscut_chaos --trials N --seed S.
add_executable(crosscut_chaos chaos.cpp)
target_include_directories(crosscut_chaos PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(crosscut_chaos PRIVATE SQLite::SQLite3 CLI11::CLI11 absl::str_format
  spdlog::spdlog)
target_compile_definitions(crosscut_chaos PRIVATE
  CROSSCUT_SERVER_BIN="$<TARGET_FILE:crosscut-server>"
  CROSSCUT_WORKER_BIN="$<TARGET_FILE:crosscut-worker>"
  CROSSCUT_CLI_BIN="$<TARGET_FILE:crosscut>")
add_dependencies(crosscut_chaos crosscut-server crosscut-worker crosscut)

# The workers' lease latency with 10 000 queued jobs and 50 clients watching, against none
# (docs/reliability.md): build/bench/crosscut_load.
add_executable(crosscut_load load.cpp)
target_link_libraries(crosscut_load PRIVATE crosscut_server CLI11::CLI11)
