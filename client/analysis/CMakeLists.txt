# The calibration's pure math (designs, least squares, desirability, equations files):
# no DEM, no RPC, unit-tested in tests/client/.
add_library(crosscut_analysis STATIC statistics.cpp regression.cpp desirability.cpp design.cpp equations.cpp)
target_include_directories(crosscut_analysis PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(crosscut_analysis PUBLIC Eigen3::Eigen absl::status absl::statusor absl::str_format yaml-cpp)
