cmake_minimum_required(VERSION 3.25)
project(crosscut VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

# Bit-identical results for any thread count and any vector width need the same
# rounding everywhere: forbid the compiler from fusing multiply-adds on its own.
add_compile_options(-Wall -Wextra -Wpedantic -Wno-missing-field-initializers -ffp-contract=off)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(TBB REQUIRED CONFIG)
find_package(absl REQUIRED CONFIG)
find_package(spdlog REQUIRED CONFIG)
find_package(fmt REQUIRED CONFIG)
find_package(yaml-cpp REQUIRED CONFIG)
find_package(CLI11 REQUIRED CONFIG)
find_package(SQLite3 REQUIRED)
find_package(Protobuf REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(GRPCPP REQUIRED IMPORTED_TARGET grpc++)
find_program(GRPC_CPP_PLUGIN grpc_cpp_plugin REQUIRED)

# The instruction set everything is compiled for (docs/performance.md, "Instruction set"):
# host (the default: the widest of the next three this CPU runs, as GROMACS picks its SIMD),
# baseline (x86-64 with SSE2, runs on any x86-64), x86-64-v3 (AVX2 and FMA), x86-64-v4
# (AVX-512) or native (this CPU's). It is part of the kernel version, so that results are
# treated as identical only when they came from the same arithmetic; a binary started on a
# CPU without its instruction set says so and stops (dem/isa_guard.cpp).
set(CROSSCUT_ISA "host" CACHE STRING "host, baseline, x86-64-v3, x86-64-v4 or native")
set_property(CACHE CROSSCUT_ISA PROPERTY STRINGS host baseline x86-64-v3 x86-64-v4 native)
if(NOT CROSSCUT_ISA MATCHES "^(host|baseline|x86-64-v3|x86-64-v4|native)$")
  message(FATAL_ERROR "CROSSCUT_ISA=${CROSSCUT_ISA} must be host, baseline, x86-64-v3, x86-64-v4 or native")
endif()
if(CROSSCUT_ISA STREQUAL "host")
  try_run(host_isa_ran host_isa_compiled SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/scripts/host_isa.cpp
    RUN_OUTPUT_VARIABLE host_isa)
  if(NOT host_isa_compiled OR NOT host_isa_ran EQUAL 0
     OR NOT host_isa MATCHES "^(baseline|x86-64-v3|x86-64-v4)$")
    message(FATAL_ERROR "CROSSCUT_ISA=host: scripts/host_isa.cpp did not tell this CPU's "
      "instruction set (compiled=${host_isa_compiled}, ran=${host_isa_ran}, said='${host_isa}'); "
      "choose one with -DCROSSCUT_ISA=baseline, x86-64-v3 or x86-64-v4")
  endif()
  set(CROSSCUT_ISA_BUILT "${host_isa}")
  message(STATUS "crosscut: instruction set ${host_isa} (CROSSCUT_ISA=host, this CPU's widest); "
    "for a binary that runs on any x86-64: -DCROSSCUT_ISA=baseline")
else()
  set(CROSSCUT_ISA_BUILT "${CROSSCUT_ISA}")
endif()
# What the build was compiled for, for scripts/test.sh to read back from the cache.
set(CROSSCUT_ISA_BUILT "${CROSSCUT_ISA_BUILT}" CACHE INTERNAL "the instruction set built")
if(NOT CROSSCUT_ISA_BUILT STREQUAL "baseline")
  add_compile_options(-march=${CROSSCUT_ISA_BUILT})
  # g++ 12 with AVX2 or AVX-512 reports false positives by the hundred: the AVX-512
  # intrinsics' self-assigned undefined value ("__Y = __Y") inlined into Eigen's kernels (maybe-uninitialized),
  # and overlapping copies in std::string's inlined assignments (restrict). g++ 13 does not.
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
    add_compile_options(-Wno-maybe-uninitialized -Wno-restrict)
  endif()
endif()
# The kernel version stored with every result: project version, commit (read at every
# build, not at configure time: scripts/kernel_version.cmake) and instruction set.
set(CROSSCUT_GENERATED_DIR "${CMAKE_BINARY_DIR}/generated")
add_custom_target(crosscut_kernel_version
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}
          -DOUT=${CROSSCUT_GENERATED_DIR}/crosscut/kernel_version.h
          -DPROJECT_VERSION=${PROJECT_VERSION} -DISA=${CROSSCUT_ISA_BUILT}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/scripts/kernel_version.cmake
  BYPRODUCTS ${CROSSCUT_GENERATED_DIR}/crosscut/kernel_version.h
  COMMENT "Reading the kernel version from git"
  VERBATIM)

# Data shipped with the repository (benchmark initial states), found at run time.
set(CROSSCUT_DATA_DIR "${CMAKE_CURRENT_SOURCE_DIR}/data")

add_subdirectory(dem)
add_subdirectory(proto)
add_subdirectory(common)
add_subdirectory(db)
add_subdirectory(server)
add_subdirectory(worker)
add_subdirectory(client)

enable_testing()
add_subdirectory(tests)
add_subdirectory(bench)
