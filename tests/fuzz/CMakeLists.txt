# Fuzz targets (docs/reliability.md), one per kind of input: the scene file, the sweep
# spec, the equations and goals files, the measurement CSV and every request message of
# the server. With CROSSCUT_FUZZ=ON (clang, scripts/fuzz.sh) libFuzzer drives them under
# ASan and UBSan; otherwise they are built with a replay main, and ctest replays the kept
# corpus (tests/fuzz/corpus/TARGET) through them.
option(CROSSCUT_FUZZ "build the fuzz targets with libFuzzer (clang; scripts/fuzz.sh)" OFF)

set(CROSSCUT_FUZZ_TARGETS scene sweep_spec equations measurements rpc)
set(crosscut_fuzz_libs_scene crosscut_dem)
set(crosscut_fuzz_libs_sweep_spec crosscut_sweep)
set(crosscut_fuzz_libs_equations crosscut_analysis)
set(crosscut_fuzz_libs_measurements crosscut_loop)
set(crosscut_fuzz_libs_rpc crosscut_server SQLite::SQLite3)

foreach(target ${CROSSCUT_FUZZ_TARGETS})
  add_executable(crosscut_fuzz_${target} fuzz_${target}.cpp)
  target_include_directories(crosscut_fuzz_${target} PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(crosscut_fuzz_${target} PRIVATE ${crosscut_fuzz_libs_${target}})
  if(CROSSCUT_FUZZ)
    target_link_options(crosscut_fuzz_${target} PRIVATE -fsanitize=fuzzer)
  else()
    target_sources(crosscut_fuzz_${target} PRIVATE replay_main.cpp)
    add_test(NAME fuzz_replay_${target}
             COMMAND crosscut_fuzz_${target} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${target})
    set_tests_properties(fuzz_replay_${target} PROPERTIES LABELS fuzz TIMEOUT 600)
  endif()
endforeach()
