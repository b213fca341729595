#pragma once
// The sweep server: the Sweeps service for clients, the Workers service for workers and
// the standard gRPC health service, over one results database it alone writes.
// Embeddable (`crosscut run` starts one in-process) and the body of crosscut-server.
#include <atomic>
#include <memory>
#include <string>
#include <thread>

#include "absl/status/statusor.h"
#include "common/clock.h"
#include "db/file_lock.h"
#include "db/results_db.h"
#include "server/sweep_spec.h"

namespace grpc {
class Server;
class Service;
}

namespace crosscut {

struct ServerOptions {
  std::string listen = "127.0.0.1:0";  // port 0: the system picks one (see port())
  std::string db_path = "crosscut.db";
  // Who holds db_path (its lock file, db_path + ".lock", says so to a second server).
  std::string holder = "crosscut-server";
  // Bearer token every call must carry (empty: none). Required, with TLS, when the
  // server listens beyond loopback.
  std::string token;
  std::string tls_cert_path, tls_key_path;
  db::LeasePolicy lease;
  // > 0: the results database may grow to this many MiB; past it, results are refused as
  // on a full disk (the workers keep them and retry) until the server restarts with room.
  double max_db_mib = 0.0;
  SweepLimits limits;
  double watch_interval_s = 0.25;  // how often WatchSweep looks for a change
  double reap_interval_s = 1.0;    // how often expired leases are re-queued
  // What the server reads the time from (lease deadlines, timestamps) and waits on
  // (watches, the reaper). Tests: a ManualClock.
  std::shared_ptr<Clock> clock = RealClock();
};

// True for 127.0.0.1, localhost, [::1] and unix sockets.
bool IsLoopback(const std::string& address);

class SweepServer {
 public:
  static absl::StatusOr<std::unique_ptr<SweepServer>> Start(const ServerOptions& options);
  ~SweepServer();
  int port() const { return port_; }
  std::string address() const;
  db::ResultsDb& database() { return *db_; }
  // Stops accepting calls, ends open watches, waits for handlers.
  void Shutdown();
  void Wait();

 private:
  SweepServer() = default;
  class SweepsService;
  class WorkersService;
  ServerOptions options_;
  std::string since_;                   // start time, for the lock's note
  std::unique_ptr<db::FileLock> lock_;  // before db_: released after it is closed
  std::unique_ptr<db::ResultsDb> db_;
  std::unique_ptr<SweepsService> sweeps_;
  std::unique_ptr<WorkersService> workers_;
  std::unique_ptr<grpc::Service> loop_;  // the Loop service (server/loop_service.h)
  std::unique_ptr<grpc::Server> server_;
  std::atomic<bool> stopping_{false};
  std::thread reaper_;
  int port_ = 0;
};

}  // namespace crosscut
