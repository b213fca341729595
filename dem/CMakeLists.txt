file(GLOB CROSSCUT_EFFECT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/effects/*/*.cpp)
file(GLOB CROSSCUT_DEM_EXTRA_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/scene/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/validation/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/io/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/measure/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/scenarios/*.cpp)
add_library(crosscut_dem
  particles.cpp
  model_spec.cpp
  contact_model.cpp
  walls.cpp
  simulation.cpp
  effects/builtin_effects.cpp
  ${CROSSCUT_EFFECT_SOURCES}
  ${CROSSCUT_DEM_EXTRA_SOURCES}
)
target_include_directories(crosscut_dem PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(crosscut_dem PUBLIC Eigen3::Eigen TBB::tbb absl::status absl::statusor
  absl::str_format spdlog::spdlog fmt::fmt yaml-cpp)
target_compile_definitions(crosscut_dem PRIVATE CROSSCUT_DATA_DIR="${CROSSCUT_DATA_DIR}"
  CROSSCUT_KERNEL_VERSION="${CROSSCUT_KERNEL_VERSION}")
