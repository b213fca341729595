#include "client/service_session.h"

#include <algorithm>

#include "server/sweep_server.h"
#include "spdlog/spdlog.h"
#include "worker/worker.h"

namespace crosscut {

absl::StatusOr<std::unique_ptr<ServiceSession>> ServiceSession::Open(const SessionOptions& options) {
  std::unique_ptr<ServiceSession> session(new ServiceSession());
  session->options_ = options;
  Connection connection = options.connection;
  if (!options.remote) {
    ServerOptions server_options;
    server_options.listen = "127.0.0.1:0";
    server_options.db_path = options.db_path;
    server_options.holder = options.holder;
    absl::StatusOr<std::unique_ptr<SweepServer>> server = SweepServer::Start(server_options);
    if (!server.ok()) return server.status();
    session->server_ = std::move(*server);
    connection = Connection{session->server_->address(), "", "", connection.deadline_s};
  }
  absl::StatusOr<Client> client = Client::Connect(connection);
  if (!client.ok()) return client.status();
  session->client_ = std::make_unique<Client>(std::move(*client));
  return session;
}

std::string ServiceSession::where() const {
  return embedded() ? options_.db_path : options_.connection.server;
}

absl::Status ServiceSession::StartWorkers() {
  if (!embedded() || worker_) return absl::OkStatus();
  WorkerOptions w;
  w.server = server_->address();
  w.jobs = options_.jobs > 0 ? options_.jobs
                             : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  w.threads = options_.threads;
  w.name = "embedded";
  w.idle_poll_s = 0.05;
  if (absl::Status v = Worker::Validate(w); !v.ok()) return v;
  worker_ = std::make_unique<Worker>(w);
  workers_ = std::thread([this] {
    if (absl::Status s = worker_->Run(stop_); !s.ok())
      spdlog::error("embedded workers stopped: {}", std::string(s.message()));
  });
  return absl::OkStatus();
}

ServiceSession::~ServiceSession() {
  stop_ = true;
  if (workers_.joinable()) workers_.join();
  client_.reset();
  if (server_) server_->Shutdown();
}

void AddSessionOptions(CLI::App* app, SessionOptions* options) {
  app->add_option("--db", options->db_path,
                  "results database file, served here (the default; as crosscut run)")
      ->capture_default_str();
  app->add_option_function<std::string>(
         "--server",
         [options](const std::string& address) {
           options->connection.server = address;
           options->remote = true;
         },
         "a crosscut-server's address host:port instead of --db")
      ->excludes("--db");
  app->add_option("--token-file", options->connection.token_file,
                  "file holding the server's bearer token");
  app->add_option("--tls-ca", options->connection.tls_ca,
                  "PEM of the CA of the server's certificate (TLS on)");
  app->add_option("--jobs", options->jobs, "embedded: jobs at once (0 = one per core)")
      ->check(CLI::Range(0, 256));
  app->add_option("--threads", options->threads, "TBB threads per job")->check(CLI::Range(1, 1024));
}

}  // namespace crosscut
