add_subdirectory(analysis)
add_executable(crosscut main.cpp table.cpp bench_command.cpp scenario_commands.cpp lab_test_command.cpp
  sweep_commands.cpp service_client.cpp calibrate_command.cpp)
target_include_directories(crosscut PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(crosscut PRIVATE crosscut_dem crosscut_server crosscut_worker crosscut_analysis CLI11::CLI11)
target_compile_definitions(crosscut PRIVATE CROSSCUT_DATA_DIR="${CROSSCUT_DATA_DIR}"
  CROSSCUT_BENCH_DIR="${PROJECT_SOURCE_DIR}/bench")
