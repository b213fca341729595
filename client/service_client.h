#pragma once
// A client of the sweep server for the commands: one channel, the bearer token and a
// deadline on every call; submit a spec, and follow a sweep to its end.
#include <grpcpp/grpcpp.h>

#include <memory>
#include <string>

#include "absl/status/statusor.h"
#include "crosscut.grpc.pb.h"

namespace crosscut {

struct Connection {
  std::string server = "127.0.0.1:50051";
  std::string token_file, tls_ca;
  double deadline_s = 30.0;
};

absl::StatusOr<std::string> ReadText(const std::string& path, const std::string& option);

// The generated client of the Sweeps service.
using SweepsService = decltype(v1::Sweeps::NewStub(nullptr))::element_type;
// And of the Loop service (measurements, model versions, comparisons).
using LoopService = decltype(v1::Loop::NewStub(nullptr))::element_type;

class Client {
 public:
  static absl::StatusOr<Client> Connect(const Connection& c);
  // A context with the deadline (0 = the connection's) and the token.
  std::unique_ptr<grpc::ClientContext> Context(double deadline_s = 0.0) const;
  SweepsService& sweeps() { return *sweeps_; }
  LoopService& loop() { return *loop_; }
  const std::string& server() const { return server_; }

 private:
  std::unique_ptr<SweepsService> sweeps_;
  std::unique_ptr<LoopService> loop_;
  std::string server_;
  std::string token_;
  double deadline_s_ = 30.0;
};

// Prints the failed call's message and status (for UNAVAILABLE: the server's address and
// how to start one); the exit code (2 for a refused argument).
int Fail(const std::string& what, const grpc::Status& s, const std::string& server);
// Submits a spec; logs the sweep's size. 0 on success.
// `source` is what the server's errors call the spec (its file name); empty: "sweep spec".
int SubmitYaml(Client& client, const std::string& spec, int64_t* sweep_id,
               const std::string& source = "");

struct WatchOptions {
  bool quiet = false;
  double reconnect_s = 300.0;
};
// Follows the sweep until it has finished, riding out a server restart. 0 when every
// job is done, 1 if one failed, 3 if some were cancelled.
int Watch(Client& client, int64_t sweep_id, const WatchOptions& options, v1::SweepStatus* last);

}  // namespace crosscut
