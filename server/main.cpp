// crosscut-server: queues sweep jobs, leases them to workers, keeps their results.
#include <chrono>
#include <csignal>
#include <fstream>
#include <iostream>
#include <thread>

#include "CLI/CLI.hpp"
#include "absl/strings/str_format.h"
#include "client/cli_parse.h"
#include "db/file_checks.h"
#include "proto/credentials.h"
#include "server/sweep_server.h"
#include "spdlog/spdlog.h"

namespace {
std::atomic<bool> g_stop{false};
void OnSignal(int) { g_stop = true; }

// --backup: a consistent, checked copy of the results database, then exit.
int Backup(const std::string& db_path, const std::string& dest) {
  const auto start = std::chrono::steady_clock::now();
  absl::StatusOr<crosscut::db::BackupReport> report = crosscut::db::BackupDatabase(db_path, dest);
  if (!report.ok()) {
    std::cerr << "crosscut-server: " << report.status().message() << "\n";
    return 1;
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::cout << absl::StrFormat(
      "crosscut-server: backup of %s to %s: %d pages, %.2f MiB in %.2f s, "
      "integrity_check ok\n",
      db_path, dest, report->pages, report->bytes / 1048576.0, seconds);
  return 0;
}
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"crosscut-server: the sweep queue and results database of crosscut"};
  crosscut::ServerOptions options;
  options.listen = "127.0.0.1:50051";
  std::string token_file, log_level = "info", port_file;
  app.add_option("--listen", options.listen,
                 "address to listen on; beyond loopback needs --token-file and TLS")
      ->capture_default_str();
  app.add_option("--db", options.db_path, "results database (SQLite) file")->capture_default_str();
  app.add_option("--token-file", token_file, "file holding the bearer token every call must carry");
  app.add_option("--tls-cert", options.tls_cert_path, "server certificate, PEM");
  app.add_option("--tls-key", options.tls_key_path, "server private key, PEM");
  app.add_option("--lease-seconds", options.lease.lease_seconds,
                 "lease length renewed by each heartbeat, s")
      ->capture_default_str();
  app.add_option("--max-attempts", options.lease.max_attempts,
                 "leases a job may get before it fails")
      ->capture_default_str();
  app.add_option("--max-jobs-per-sweep", options.limits.max_jobs, "cap on a sweep's jobs")
      ->capture_default_str();
  app.add_option("--max-particles-per-job", options.limits.max_particles,
                 "cap on the particles alive in one job")
      ->capture_default_str();
  app.add_option("--max-db-mib", options.max_db_mib,
                 "cap on the results database's size, MiB (0: none); past it results are "
                 "refused as on a full disk and the workers retry")
      ->capture_default_str();
  std::string backup;
  app.add_option("--backup", backup,
                 "copy --db to this file consistently (while a server serves it, or not), "
                 "check the copy, and exit");
  app.add_option("--port-file", port_file,
                 "write the port listened on to this file (for --listen HOST:0)");
  app.add_option("--log-level", log_level, "trace, debug, info, warn, error")
      ->capture_default_str();
  if (std::optional<int> rc = crosscut::ParseCommandLine(app, "crosscut-server", argc, argv))
    return *rc;
  spdlog::set_level(spdlog::level::from_str(log_level));
  if (!token_file.empty()) {
    absl::StatusOr<std::string> token = crosscut::ReadBearerTokenFile(token_file);
    if (!token.ok()) {
      std::cerr << "crosscut-server: " << token.status().message() << "\n";
      return 2;
    }
    options.token = *token;
  }
  if (!backup.empty()) return Backup(options.db_path, backup);
  if (!(options.max_db_mib >= 0)) {
    std::cerr << "crosscut-server: --max-db-mib=" << options.max_db_mib << " must be >= 0 MiB\n";
    return 2;
  }
  if (options.limits.max_jobs < 1 || options.limits.max_particles < 1) {
    std::cerr << "crosscut-server: --max-jobs-per-sweep and --max-particles-per-job must be >= 1\n";
    return 2;
  }
  absl::StatusOr<std::unique_ptr<crosscut::SweepServer>> server =
      crosscut::SweepServer::Start(options);
  if (!server.ok()) {
    std::cerr << "crosscut-server: " << server.status().message() << "\n";
    return 1;
  }
  if (!port_file.empty()) {
    const std::string tmp = port_file + ".tmp";
    std::ofstream(tmp) << (*server)->port() << "\n";
    std::rename(tmp.c_str(), port_file.c_str());
  }
  std::signal(SIGTERM, OnSignal);
  std::signal(SIGINT, OnSignal);
  while (!g_stop) std::this_thread::sleep_for(std::chrono::milliseconds(100));
  spdlog::info("server: stopping");
  (*server)->Shutdown();
  return 0;
}
