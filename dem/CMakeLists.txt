# crosscut_kernel: the DEM engine and its physics (particles, walls, model specs, the contact
# model and its effects, the simulation, the analytic validation experiments). It links
# Eigen, TBB and absl (and fmt, for model_spec's shortest round-trip number format); no
# YAML, no logging, no data files.
file(GLOB CROSSCUT_EFFECT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/effects/*/*.cpp)
add_library(crosscut_kernel
  particles.cpp
  model_spec.cpp
  contact_model.cpp
  walls.cpp
  simulation.cpp
  effects/builtin_effects.cpp
  ${CROSSCUT_EFFECT_SOURCES}
  validation/experiments.cpp
)
target_include_directories(crosscut_kernel PUBLIC ${PROJECT_SOURCE_DIR})
# The CPU check (isa_guard.cpp) goes into every program linking the kernel as an object of
# its own, compiled for plain x86-64 (the later -march wins).
add_library(crosscut_isa_guard OBJECT isa_guard.cpp)
set_source_files_properties(isa_guard.cpp PROPERTIES COMPILE_OPTIONS "-march=x86-64")
target_compile_definitions(crosscut_isa_guard PRIVATE CROSSCUT_BUILD_ISA="${CROSSCUT_ISA_BUILT}")
target_link_libraries(crosscut_kernel INTERFACE $<TARGET_OBJECTS:crosscut_isa_guard>)
target_link_libraries(crosscut_kernel PUBLIC Eigen3::Eigen absl::status absl::statusor
  absl::str_format PRIVATE TBB::tbb fmt::fmt)

# crosscut_dem: everything around the kernel: scene files, scenarios, I/O, measurements and
# the validation cases that read data files.
file(GLOB CROSSCUT_DEM_EXTRA_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/scene/*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/io/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/measure/*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/scenarios/*.cpp)
add_library(crosscut_dem
  validation/cases.cpp
  ${CROSSCUT_DEM_EXTRA_SOURCES}
)
target_link_libraries(crosscut_dem PUBLIC crosscut_kernel TBB::tbb spdlog::spdlog fmt::fmt yaml-cpp)
target_compile_definitions(crosscut_dem PRIVATE CROSSCUT_DATA_DIR="${CROSSCUT_DATA_DIR}")
target_include_directories(crosscut_dem PRIVATE ${CROSSCUT_GENERATED_DIR})
add_dependencies(crosscut_dem crosscut_kernel_version)
