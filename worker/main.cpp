// crosscut-worker: pulls sweep jobs from a crosscut-server, runs them, reports tallies.
#include <csignal>
#include <iostream>
#include <sstream>

#include "CLI/CLI.hpp"
#include "client/cli_parse.h"
#include "proto/credentials.h"
#include "spdlog/spdlog.h"
#include "worker/worker.h"

namespace {
std::atomic<bool> g_stop{false};
void OnSignal(int) { g_stop = true; }
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"crosscut-worker: runs sweep jobs leased from a crosscut-server"};
  crosscut::WorkerOptions options;
  std::string token_file, tls_ca_path, log_level = "info";
  app.add_option("--server", options.server, "server address, host:port")->capture_default_str();
  app.add_option("--jobs", options.jobs, "jobs run at once")->capture_default_str();
  app.add_option("--threads", options.threads, "TBB threads per job")->capture_default_str();
  app.add_option("--token-file", token_file, "file holding the server's bearer token");
  app.add_option("--tls-ca", tls_ca_path,
                 "PEM of the CA that signed the server's certificate (TLS on)");
  app.add_option("--name", options.name, "worker name in the jobs table (default host:pid)");
  app.add_option("--exit-when-idle", options.exit_when_idle_s,
                 "leave after this many seconds with no job, s (0 = never)")
      ->capture_default_str();
  app.add_flag("--finish-on-stop", options.finish_on_stop,
               "on SIGTERM finish running jobs (default: return their leases at once)");
  app.add_option("--log-level", log_level, "trace, debug, info, warn, error")
      ->capture_default_str();
  if (std::optional<int> rc = crosscut::ParseCommandLine(app, "crosscut-worker", argc, argv)) return *rc;
  spdlog::set_level(spdlog::level::from_str(log_level));
  if (!token_file.empty()) {
    absl::StatusOr<std::string> token = crosscut::ReadBearerTokenFile(token_file);
    if (!token.ok()) {
      std::cerr << "crosscut-worker: " << token.status().message() << "\n";
      return 2;
    }
    options.token = *token;
  }
  // Read here so that a missing or wrong file stops the worker with its name, rather than
  // every call failing later as an unexplained handshake error.
  if (!tls_ca_path.empty()) {
    absl::StatusOr<std::string> pem = crosscut::ReadPemFile(tls_ca_path, "--tls-ca");
    if (!pem.ok()) {
      std::cerr << "crosscut-worker: " << pem.status().message() << "\n";
      return 2;
    }
    options.tls_root_pem = *pem;
  }
  if (absl::Status s = crosscut::Worker::Validate(options); !s.ok()) {
    std::cerr << "crosscut-worker: " << s.message() << "\n";
    return 2;
  }
  std::signal(SIGTERM, OnSignal);
  std::signal(SIGINT, OnSignal);
  crosscut::Worker worker(options);
  if (absl::Status s = worker.Run(g_stop); !s.ok()) {
    std::cerr << "crosscut-worker: " << s.message() << "\n";
    return 1;
  }
  return 0;
}
