# The tutorial's example effects (docs/adding-an-effect.md), compiled into their own test
# binary and not into the default catalogue: examples/effects/<name>.cpp, its test
# <name>_test.cpp and its row in catalogue.cpp.
file(GLOB CROSSCUT_EXAMPLE_EFFECT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(crosscut_example_effect_tests ${CROSSCUT_EXAMPLE_EFFECT_SOURCES})
target_link_libraries(crosscut_example_effect_tests PRIVATE crosscut_loop crosscut_dem crosscut_server GTest::gtest)
target_compile_definitions(crosscut_example_effect_tests PRIVATE CROSSCUT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(crosscut_example_effect_tests PROPERTIES LABELS unit DISCOVERY_TIMEOUT 60
  TEST_PREFIX "example.")

# crosscut itself with the example effects in its catalogue: what a user's own build of
# crosscut with the effect they added is (docs/loop-tutorial.md runs it). Its embedded
# workers know the effects; a separate crosscut-worker would need them too.
add_executable(crosscut-with-examples ${PROJECT_SOURCE_DIR}/client/main.cpp catalogue.cpp
  dmt_adhesion.cpp rolling_viscous.cpp)
target_link_libraries(crosscut-with-examples PRIVATE crosscut_commands)
target_compile_definitions(crosscut-with-examples PRIVATE CROSSCUT_WITH_EXAMPLE_EFFECTS=1)
