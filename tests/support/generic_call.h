#pragma once
// One call of any method ("/package.Service/Method") with raw request bytes, through gRPC's
// generic stub, unary and streaming alike: the server decodes the bytes itself. Every reply
// is read (the status waits for them), a stream's until its deadline. For tests that walk
// every method and for the RPC fuzz target.
#include <grpcpp/generic/generic_stub.h>
#include <grpcpp/grpcpp.h>

#include <chrono>
#include <memory>
#include <string>

namespace crosscut::testing {

inline grpc::Status GenericCall(grpc::GenericStub& stub, const std::string& method,
                                const std::string& request, std::chrono::milliseconds deadline) {
  grpc::CompletionQueue queue;
  grpc::ClientContext context;
  context.set_deadline(std::chrono::system_clock::now() + deadline);
  auto await = [&queue] {
    void* tag = nullptr;
    bool ok = false;
    queue.Next(&tag, &ok);
    return ok;
  };
  std::unique_ptr<grpc::GenericClientAsyncReaderWriter> call =
      stub.PrepareCall(&context, method, &queue);
  call->StartCall(nullptr);
  await();
  grpc::Slice bytes(request);
  call->Write(grpc::ByteBuffer(&bytes, 1), nullptr);
  await();
  call->WritesDone(nullptr);
  await();
  grpc::ByteBuffer reply;
  do {
    call->Read(&reply, nullptr);
  } while (await());
  grpc::Status status;
  call->Finish(&status, nullptr);
  await();
  queue.Shutdown();
  void* tag = nullptr;
  bool ok = false;
  while (queue.Next(&tag, &ok)) {
  }
  return status;
}

}  // namespace crosscut::testing
