# crosscut.proto -> C++ messages and gRPC stubs, one static library.
add_library(crosscut_proto STATIC crosscut.proto health.proto)
target_link_libraries(crosscut_proto PUBLIC protobuf::libprotobuf PkgConfig::GRPCPP)
target_include_directories(crosscut_proto PUBLIC ${CMAKE_CURRENT_BINARY_DIR})
protobuf_generate(TARGET crosscut_proto LANGUAGE cpp)
protobuf_generate(TARGET crosscut_proto LANGUAGE grpc GENERATE_EXTENSIONS .grpc.pb.h .grpc.pb.cc
  PLUGIN "protoc-gen-grpc=${GRPC_CPP_PLUGIN}")
