find_package(GTest REQUIRED)
include(GoogleTest)

# Unit tests: every tests/**/*_test.cpp file joins one binary, labelled `unit`.
file(GLOB_RECURSE CROSSCUT_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
add_executable(crosscut_tests ${CROSSCUT_TEST_SOURCES})
target_link_libraries(crosscut_tests PRIVATE crosscut_loop crosscut_report crosscut_dem crosscut_server crosscut_worker crosscut_analysis GTest::gtest GTest::gtest_main)
target_compile_definitions(crosscut_tests PRIVATE CROSSCUT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(crosscut_tests PROPERTIES LABELS unit DISCOVERY_TIMEOUT 60)

# Physics validation: the same cases `crosscut validate` prints, one ctest per kind.
foreach(kind restitution incline rolling adhesion fall energy drag conservation determinism)
  add_test(NAME validate_${kind} COMMAND crosscut validate --filter ${kind}_)
  set_tests_properties(validate_${kind} PROPERTIES LABELS validation TIMEOUT 900)
endforeach()

# Integration tests: real crosscut-server, crosscut-worker and crosscut processes on
# 127.0.0.1 (tests/service/*_itest.cpp), labelled `integration`.
file(GLOB CROSSCUT_ITEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/service/*_itest.cpp)
add_executable(crosscut_service_tests ${CROSSCUT_ITEST_SOURCES})
target_link_libraries(crosscut_service_tests PRIVATE crosscut_db GTest::gtest GTest::gtest_main)
target_compile_definitions(crosscut_service_tests PRIVATE
  CROSSCUT_SERVER_BIN="$<TARGET_FILE:crosscut-server>"
  CROSSCUT_WORKER_BIN="$<TARGET_FILE:crosscut-worker>"
  CROSSCUT_CLI_BIN="$<TARGET_FILE:crosscut>"
  CROSSCUT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(crosscut_service_tests crosscut-server crosscut-worker crosscut)
gtest_discover_tests(crosscut_service_tests PROPERTIES LABELS integration RUN_SERIAL TRUE
  DISCOVERY_TIMEOUT 60)

# The bit-identical record (docs/golden/README.md): the smoke cutter and the smoke lifting
# cylinder must reproduce docs/golden/ byte for byte; `scripts/golden.sh check full` adds
# every validation case and the paper preset at smoke (outside CI, before and after a
# structural change).
add_test(NAME golden_quick COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/golden.sh check quick)
set_tests_properties(golden_quick PROPERTIES LABELS golden TIMEOUT 900
  ENVIRONMENT "CROSSCUT_CLI=$<TARGET_FILE:crosscut>")

# Style: no function in dem/, server/, worker/ or db/ over 150 lines (universal-ctags).
add_test(NAME function_length COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/check-function-length.sh)
set_tests_properties(function_length PROPERTIES LABELS style TIMEOUT 120)

# Is compare's uncertainty honest? 20 synthetic sets from one truth (the sphere drop:
# seconds); the lifting cylinder's 20 sets at smoke are the benchmark's (docs/measurements.md).
add_test(NAME loop_calibration_quick COMMAND bash ${PROJECT_SOURCE_DIR}/bench/loop-calibration.sh
  --preset sphere-drop --sets 20 --crosscut $<TARGET_FILE:crosscut>)
set_tests_properties(loop_calibration_quick PROPERTIES LABELS integration TIMEOUT 300)

# Blind trials of diagnose and fit: 6 hidden effects or decoys on the sphere tests (about
# half a minute a trial); the 40-trial figures are docs/diagnose.md's. Six trials are a gate
# against regressions, not the figure: at the 40-trial rate (0.97) six give 3 of 6 or fewer
# one time in 2 500. Seed 1 gives 6 of 6.
add_test(NAME identifiability_quick COMMAND bash ${PROJECT_SOURCE_DIR}/bench/identifiability.sh
  --trials 6 --seed 1 --min-rate 0.66 --crosscut $<TARGET_FILE:crosscut>)
set_tests_properties(identifiability_quick PROPERTIES LABELS integration TIMEOUT 900)

# The HTML reports rendered by headless Chromium (docs/report.md): not blank, no console
# message, nothing fetched, each figure with its series and points. About a minute (four
# smoke cutter runs).
add_test(NAME report_browser COMMAND bash ${PROJECT_SOURCE_DIR}/tests/report/browser_test.sh
  $<TARGET_FILE:crosscut>)
set_tests_properties(report_browser PROPERTIES LABELS integration TIMEOUT 900)

# The cutter's ParaView output read back by Python's XML parser (docs/cutter.md): valid PVD
# and VTU, every documented array with one value per point or cell, ascii and binary.
add_test(NAME cutter_vtk_readback COMMAND bash ${PROJECT_SOURCE_DIR}/tests/report/vtk_test.sh
  $<TARGET_FILE:crosscut>)
set_tests_properties(cutter_vtk_readback PROPERTIES LABELS integration TIMEOUT 600)

# docs/loop-tutorial.md's data sets import and the bare model fails on both.
add_test(NAME tutorial_data COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/tutorial-check.sh
  $<TARGET_FILE:crosscut>)
set_tests_properties(tutorial_data PROPERTIES LABELS integration TIMEOUT 300)

# The tutorial's example effects (docs/adding-an-effect.md) in a test binary of their own.
add_subdirectory(${PROJECT_SOURCE_DIR}/examples/effects ${CMAKE_BINARY_DIR}/examples/effects)

# Fuzz targets, and the replay of their kept corpus (tests/fuzz/CMakeLists.txt).
add_subdirectory(fuzz)

# docs/physics.md's effect and parameter tables are the catalogue's own Markdown.
add_test(NAME physics_table COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/physics-table.sh check)
set_tests_properties(physics_table PROPERTIES LABELS style TIMEOUT 60
  ENVIRONMENT "CROSSCUT_CLI=$<TARGET_FILE:crosscut>")

# Randomized faults against real processes (docs/reliability.md): 10 trials of a 12-job
# smoke cutter sweep with workers and the server killed, restarted and stopped past their
# lease; every job done once with the undisturbed result. About 6 minutes; the 100-trial
# figures are the benchmark's.
add_test(NAME chaos_quick COMMAND crosscut_chaos --trials 10 --seed 1)
set_tests_properties(chaos_quick PROPERTIES LABELS integration RUN_SERIAL TRUE TIMEOUT 1800)
