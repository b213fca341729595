# crosscut.proto -> C++ messages and gRPC stubs, and the bearer token every side reads
# the same way, one static library.
add_library(crosscut_proto STATIC crosscut.proto health.proto credentials.cpp)
target_link_libraries(crosscut_proto PUBLIC protobuf::libprotobuf PkgConfig::GRPCPP absl::status
  absl::statusor absl::str_format)
target_include_directories(crosscut_proto PUBLIC ${CMAKE_CURRENT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
protobuf_generate(TARGET crosscut_proto LANGUAGE cpp)
protobuf_generate(TARGET crosscut_proto LANGUAGE grpc GENERATE_EXTENSIONS .grpc.pb.h .grpc.pb.cc
  PLUGIN "protoc-gen-grpc=${GRPC_CPP_PLUGIN}")
