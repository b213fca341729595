# Sweep specs (shared with the client), the gRPC services and the crosscut-server binary.
add_library(crosscut_sweep STATIC sweep_spec.cpp)
target_include_directories(crosscut_sweep PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(crosscut_sweep PUBLIC crosscut_dem yaml-cpp)

# The proto translation layer, shared by the server's handlers and the worker's job runner.
add_library(crosscut_convert STATIC convert.cpp convert_loop.cpp)
target_include_directories(crosscut_convert PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(crosscut_convert PUBLIC crosscut_sweep crosscut_db crosscut_proto)

add_library(crosscut_server STATIC sweep_server.cpp loop_service.cpp)
target_include_directories(crosscut_server PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(crosscut_server PUBLIC crosscut_convert crosscut_common spdlog::spdlog)

add_executable(crosscut-server main.cpp)
target_link_libraries(crosscut-server PRIVATE crosscut_server CLI11::CLI11)
