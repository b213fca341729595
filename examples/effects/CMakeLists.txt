# The tutorial's example effects (docs/adding-an-effect.md), compiled into their own test
# binary and not into the default catalogue: examples/effects/<name>.cpp, its test
# <name>_test.cpp and its row in catalogue.cpp.
file(GLOB CROSSCUT_EXAMPLE_EFFECT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(crosscut_example_effect_tests ${CROSSCUT_EXAMPLE_EFFECT_SOURCES})
target_link_libraries(crosscut_example_effect_tests PRIVATE crosscut_loop crosscut_dem crosscut_server GTest::gtest)
target_compile_definitions(crosscut_example_effect_tests PRIVATE CROSSCUT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(crosscut_example_effect_tests PROPERTIES LABELS unit DISCOVERY_TIMEOUT 60
  TEST_PREFIX "example.")
