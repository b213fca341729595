#pragma once
// Where a command's results database is: a server (`--server ADDR`), or a file this
// process serves itself (`--db FILE`: an embedded server on loopback, and in-process
// workers when the command runs jobs), as `crosscut run` does. Either way the command
// talks to it through one Client, so it works the same on both.
#include <atomic>
#include <memory>
#include <string>
#include <thread>

#include "CLI/CLI.hpp"
#include "absl/status/statusor.h"
#include "client/service_client.h"

namespace crosscut {

class SweepServer;
class Worker;

struct SessionOptions {
  Connection connection;   // used when `remote`
  bool remote = false;     // --server given
  std::string db_path = "crosscut-run.db";
  int jobs = 0;            // embedded workers' jobs at once; 0 = one per core
  int threads = 1;         // TBB threads per job
  std::string holder = "crosscut";  // what the DB's lock file says holds it
};

class ServiceSession {
 public:
  static absl::StatusOr<std::unique_ptr<ServiceSession>> Open(const SessionOptions& options);
  ~ServiceSession();
  ServiceSession(const ServiceSession&) = delete;
  ServiceSession& operator=(const ServiceSession&) = delete;

  Client& client() { return *client_; }
  bool embedded() const { return server_ != nullptr; }
  // Where the results are, for messages: the server's address or the DB file.
  std::string where() const;
  // Embedded: starts the in-process workers (once). Remote: nothing; the server's
  // workers run the jobs.
  absl::Status StartWorkers();

 private:
  ServiceSession() = default;
  SessionOptions options_;
  std::unique_ptr<SweepServer> server_;
  std::unique_ptr<Client> client_;
  std::unique_ptr<Worker> worker_;
  std::atomic<bool> stop_{false};
  std::thread workers_;
};

// Adds --server, --db and the connection options to a loop command. `remote` is set
// when --server is given.
void AddSessionOptions(CLI::App* app, SessionOptions* options);

}  // namespace crosscut
