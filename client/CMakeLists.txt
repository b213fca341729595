add_subdirectory(analysis)
# The loop's pure parts (measurement files, the comparison's figures, the candidates and
# the diagnosis's statistics), shared with the tests.
add_library(crosscut_loop STATIC loop/compare.cpp loop/measurement_file.cpp loop/candidates.cpp
  loop/diagnosis.cpp loop/signature.cpp)
target_include_directories(crosscut_loop PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(crosscut_loop PUBLIC crosscut_convert crosscut_dem crosscut_analysis)

# The typed tables, and the HTML reports' pages and their SVG charts (pure: protos in, HTML
# out), shared with the tests.
add_library(crosscut_report STATIC table.cpp report/svg_plot.cpp report/html_page.cpp
  report/sweep_report.cpp report/loop_report.cpp report/calibration_report.cpp
  report/labels.cpp extraction_se.cpp fse_free_cells.cpp)
target_include_directories(crosscut_report PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(crosscut_report PUBLIC crosscut_convert crosscut_dem crosscut_analysis fmt::fmt)

# The commands, apart from main.cpp: the crosscut binary is main.cpp and these, and a build
# with effects of its own (examples/effects: crosscut-with-examples) links the same.
add_library(crosscut_commands STATIC bench_command.cpp scenario_commands.cpp
  lab_test_command.cpp sweep_commands.cpp service_client.cpp service_session.cpp
  calibrate_command.cpp loop/loop_commands.cpp loop/compare_command.cpp
  loop/diagnose_command.cpp loop/fit_command.cpp loop/identifiability_command.cpp
  report/report_command.cpp)
target_include_directories(crosscut_commands PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(crosscut_commands PUBLIC crosscut_loop crosscut_report crosscut_dem crosscut_server
  crosscut_worker crosscut_analysis CLI11::CLI11)
target_compile_definitions(crosscut_commands PUBLIC CROSSCUT_DATA_DIR="${CROSSCUT_DATA_DIR}"
  CROSSCUT_BENCH_DIR="${PROJECT_SOURCE_DIR}/bench")

add_executable(crosscut main.cpp)
target_link_libraries(crosscut PRIVATE crosscut_commands)
