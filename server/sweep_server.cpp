#include "server/sweep_server.h"

#include <grpcpp/grpcpp.h>
#include <grpcpp/health_check_service_interface.h>
#include <netdb.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <ctime>
#include <map>
#include <mutex>

#include "absl/strings/str_format.h"
#include "crosscut.grpc.pb.h"
#include "dem/scenarios/catalog.h"
#include "proto/credentials.h"
#include "server/convert.h"
#include "server/guarded.h"
#include "server/loop_service.h"
#include "spdlog/spdlog.h"

namespace crosscut {
namespace {

grpc::Status CheckJobCall(int64_t job_id, const std::string& token) {
  if (job_id <= 0) {
    return grpc::Status(grpc::StatusCode::INVALID_ARGUMENT,
                        absl::StrFormat("job_id=%d must be > 0", job_id));
  }
  if (token.empty()) {
    return grpc::Status(grpc::StatusCode::INVALID_ARGUMENT, "attempt_token: must not be empty");
  }
  return grpc::Status::OK;
}

// gRPC says only that it could not bind (in its own log); a bind of our own finds out
// why, to tell the user. Empty when that bind works (the cause was elsewhere).
std::string WhyCannotListen(const std::string& address) {
  const size_t colon = address.rfind(':');
  if (address.rfind("unix:", 0) == 0 || colon == std::string::npos) return "";
  std::string host = address.substr(0, colon);
  const std::string port = address.substr(colon + 1);
  if (host.size() >= 2 && host.front() == '[' && host.back() == ']')
    host = host.substr(1, host.size() - 2);
  addrinfo hints{};
  hints.ai_family = AF_UNSPEC;
  hints.ai_socktype = SOCK_STREAM;
  hints.ai_flags = AI_PASSIVE;
  addrinfo* found = nullptr;
  if (int rc = getaddrinfo(host.empty() ? nullptr : host.c_str(), port.c_str(), &hints, &found);
      rc != 0) {
    return absl::StrFormat("cannot resolve it: %s", gai_strerror(rc));
  }
  std::string why;
  for (addrinfo* a = found; a != nullptr && why.empty(); a = a->ai_next) {
    const int fd = socket(a->ai_family, a->ai_socktype, a->ai_protocol);
    if (fd < 0) continue;
    // As gRPC does: a port in TIME_WAIT is free, only a listener makes it busy.
    const int one = 1;
    setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
    if (bind(fd, a->ai_addr, a->ai_addrlen) != 0) {
      why = errno == EADDRINUSE ? "the address is in use (another crosscut-server?)"
                                : std::strerror(errno);
    }
    close(fd);
  }
  freeaddrinfo(found);
  return why;
}

// A report the database could not store. A full disk (or the --max-db-mib cap) is the
// one the worker can wait out: it keeps the result, heartbeats its lease and retries.
grpc::Status RefusedReport(int64_t job_id, const absl::Status& why) {
  if (why.code() == absl::StatusCode::kResourceExhausted) {
    spdlog::error(
        "server: job {}'s result not stored: {}; free space (or restart with a larger "
        "--max-db-mib): the worker keeps the result and retries",
        job_id, std::string(why.message()));
    return ToGrpc(absl::ResourceExhaustedError(absl::StrFormat(
        "server: job %d's result not stored: %s; keep it and retry", job_id, why.message())));
  }
  spdlog::error("server: job {}'s result not stored: {}", job_id, std::string(why.message()));
  return ToGrpc(why);
}

std::string UtcNow(Clock& clock) {
  const std::time_t now = static_cast<std::time_t>(clock.UnixNow());
  std::tm utc{};
  gmtime_r(&now, &utc);
  char text[32];
  std::strftime(text, sizeof text, "%Y-%m-%dT%H:%M:%SZ", &utc);
  return text;
}

// What the lock file tells a second server about this one.
std::string LockNote(const ServerOptions& options, const std::string& where,
                     const std::string& since) {
  return absl::StrFormat("%s (pid %d, %s, since %s)", options.holder, getpid(), where, since);
}

// Every watcher of a sweep polls its summary each watch interval; with 50 watchers of a
// 10 000-job sweep those polls held the database long enough to starve the workers'
// leases (bench/load.cpp: p50 376 ms against 1 ms). So a summary younger than half the
// interval is shared by every watcher of the sweep: one query per sweep per half
// interval, whatever the number of watchers.
class SharedSweepPolls {
 public:
  absl::StatusOr<db::SweepSummary> Poll(int64_t sweep_id, double max_age_s, Clock& clock,
                                        db::ResultsDb& db) {
    std::lock_guard lock(mutex_);
    const double now = clock.Now();
    auto it = polls_.find(sweep_id);
    if (it != polls_.end() && now - it->second.at < max_age_s) return it->second.summary;
    absl::StatusOr<db::SweepSummary> summary = db.GetSweep(sweep_id);
    if (!summary.ok() || summary->finished()) {
      polls_.erase(sweep_id);  // nothing left to share: no entry outlives its watchers
    } else {
      polls_.insert_or_assign(sweep_id, Entry{now, *summary});
    }
    return summary;
  }

 private:
  struct Entry {
    double at;
    db::SweepSummary summary;
  };
  std::mutex mutex_;
  std::map<int64_t, Entry> polls_;
};

}  // namespace

bool IsLoopback(const std::string& address) {
  if (address.rfind("unix:", 0) == 0) return true;
  const size_t colon = address.rfind(':');
  const std::string host = colon == std::string::npos ? address : address.substr(0, colon);
  return host == "127.0.0.1" || host == "localhost" || host == "[::1]" || host == "::1";
}

class SweepServer::SweepsService final : public v1::Sweeps::Service {
 public:
  SweepsService(SweepServer& server) : server_(server) {}

  grpc::Status SubmitSweep(grpc::ServerContext* context, const v1::SubmitSweepRequest* request,
                           v1::SubmitSweepResponse* response) override {
    return Guarded(context, server_.options_.token, [&]() -> grpc::Status {
      absl::StatusOr<SweepPlan> plan =
          PlanSweep(request->spec_yaml(), server_.options_.limits,
                    request->spec_source().empty() ? "sweep spec" : request->spec_source());
      if (!plan.ok()) return ToGrpc(plan.status());
      const db::NewSweep sweep = ToNewSweep(*plan, request->spec_yaml());
      absl::StatusOr<int64_t> id = server_.db_->CreateSweep(sweep);
      if (!id.ok()) return ToGrpc(id.status());
      spdlog::info("server: sweep {} '{}' queued: {} jobs ({} {}, spec {})", *id, plan->name,
                   sweep.jobs.size(), plan->scenario, plan->scale_name, sweep.spec_hash);
      ToSubmitSweepResponse(*id, sweep, response);
      return grpc::Status::OK;
    });
  }

  grpc::Status GetSweep(grpc::ServerContext* context, const v1::SweepRef* request,
                        v1::SweepStatus* response) override {
    return Guarded(context, server_.options_.token, [&]() -> grpc::Status {
      absl::StatusOr<db::SweepSummary> s = server_.db_->GetSweep(request->sweep_id());
      if (!s.ok()) return ToGrpc(s.status());
      ToSweepStatus(*s, response);
      return grpc::Status::OK;
    });
  }

  grpc::Status ListSweeps(grpc::ServerContext* context, const v1::ListSweepsRequest*,
                          v1::ListSweepsResponse* response) override {
    return Guarded(context, server_.options_.token, [&]() -> grpc::Status {
      absl::StatusOr<std::vector<db::SweepSummary>> all = server_.db_->ListSweeps();
      if (!all.ok()) return ToGrpc(all.status());
      ToSweepList(*all, response);
      return grpc::Status::OK;
    });
  }

  grpc::Status CancelSweep(grpc::ServerContext* context, const v1::SweepRef* request,
                           v1::SweepStatus* response) override {
    return Guarded(context, server_.options_.token, [&]() -> grpc::Status {
      if (absl::Status s = server_.db_->CancelSweep(request->sweep_id()); !s.ok()) return ToGrpc(s);
      spdlog::info("server: sweep {} cancelled", request->sweep_id());
      return GetSweep(context, request, response);
    });
  }

  grpc::Status WatchSweep(grpc::ServerContext* context, const v1::SweepRef* request,
                          grpc::ServerWriter<v1::SweepStatus>* writer) override {
    return Guarded(context, server_.options_.token, [&]() -> grpc::Status {
      std::string last;
      while (!context->IsCancelled() && !server_.stopping_) {
        absl::StatusOr<db::SweepSummary> s =
            polls_.Poll(request->sweep_id(), 0.5 * server_.options_.watch_interval_s,
                        *server_.options_.clock, *server_.db_);
        if (!s.ok()) return ToGrpc(s.status());
        v1::SweepStatus status;
        ToSweepStatus(*s, &status);
        std::string now = status.SerializeAsString();
        if (now != last) {
          if (!writer->Write(status)) return grpc::Status::OK;  // the client left
          last = std::move(now);
        }
        if (s->finished()) return grpc::Status::OK;
        server_.options_.clock->SleepFor(server_.options_.watch_interval_s, [&] {
          return context->IsCancelled() || server_.stopping_.load();
        });
      }
      return grpc::Status(grpc::StatusCode::UNAVAILABLE, "server: shutting down; watch again");
    });
  }

  grpc::Status GetExtraction(grpc::ServerContext* context, const v1::SweepRef* request,
                             v1::ExtractionTable* response) override {
    return Guarded(context, server_.options_.token, [&]() -> grpc::Status {
      absl::StatusOr<std::vector<db::ExtractionRow>> rows =
          server_.db_->Extraction(request->sweep_id());
      if (!rows.ok()) return ToGrpc(rows.status());
      ToExtractionTable(*rows, response);
      return grpc::Status::OK;
    });
  }

  grpc::Status GetDelimitation(grpc::ServerContext* context, const v1::SweepRef* request,
                               v1::DelimitationTable* response) override {
    return Guarded(context, server_.options_.token, [&]() -> grpc::Status {
      absl::StatusOr<std::vector<db::DelimitationPoolRow>> rows =
          server_.db_->Delimitation(request->sweep_id());
      if (!rows.ok()) return ToGrpc(rows.status());
      ToDelimitationTable(*rows, response);
      return grpc::Status::OK;
    });
  }

  grpc::Status GetBias(grpc::ServerContext* context, const v1::SweepRef* request,
                       v1::BiasTable* response) override {
    return Guarded(context, server_.options_.token, [&]() -> grpc::Status {
      absl::StatusOr<std::vector<db::BiasRow>> rows = server_.db_->Bias(request->sweep_id());
      if (!rows.ok()) return ToGrpc(rows.status());
      ToBiasTable(*rows, response);
      return grpc::Status::OK;
    });
  }

  grpc::Status ListJobs(grpc::ServerContext* context, const v1::SweepRef* request,
                        v1::JobList* response) override {
    return Guarded(context, server_.options_.token, [&]() -> grpc::Status {
      absl::StatusOr<std::vector<db::JobRow>> rows = server_.db_->Jobs(request->sweep_id());
      if (!rows.ok()) return ToGrpc(rows.status());
      ToJobList(*rows, response);
      return grpc::Status::OK;
    });
  }

 private:
  SweepServer& server_;
  SharedSweepPolls polls_;
};

class SweepServer::WorkersService final : public v1::Workers::Service {
 public:
  WorkersService(SweepServer& server) : server_(server) {}

  grpc::Status LeaseJob(grpc::ServerContext* context, const v1::LeaseRequest* request,
                        v1::LeaseResponse* response) override {
    return Guarded(context, server_.options_.token, [&]() -> grpc::Status {
      if (request->worker().empty()) {
        return grpc::Status(grpc::StatusCode::INVALID_ARGUMENT, "worker: must name the worker");
      }
      absl::StatusOr<std::optional<db::Lease>> lease =
          server_.db_->LeaseNext(request->worker(), server_.options_.lease);
      if (!lease.ok()) return ToGrpc(lease.status());
      ToLeaseResponse(*lease, server_.options_.lease.lease_seconds, response);
      if (const std::optional<db::Lease>& l = *lease) {
        spdlog::debug("server: job {} leased to {} (attempt {})", l->job_id, request->worker(),
                      l->attempt);
      }
      return grpc::Status::OK;
    });
  }

  grpc::Status Heartbeat(grpc::ServerContext* context, const v1::HeartbeatRequest* request,
                         v1::HeartbeatResponse* response) override {
    return Guarded(context, server_.options_.token, [&]() -> grpc::Status {
      if (grpc::Status c = CheckJobCall(request->job_id(), request->attempt_token()); !c.ok())
        return c;
      if (!(request->progress() >= 0.0 && request->progress() <= 1.0)) {
        return grpc::Status(grpc::StatusCode::INVALID_ARGUMENT,
                            absl::StrFormat("progress=%g must be in [0, 1]", request->progress()));
      }
      absl::StatusOr<db::Outcome> outcome = server_.db_->Heartbeat(
          request->job_id(), request->attempt_token(), request->progress(), server_.options_.lease);
      if (!outcome.ok()) return ToGrpc(outcome.status());
      ToHeartbeatResponse(*outcome, response);
      return grpc::Status::OK;
    });
  }

  grpc::Status ReportResult(grpc::ServerContext* context, const v1::ReportRequest* request,
                            v1::ReportResponse* response) override {
    return Guarded(context, server_.options_.token, [&]() -> grpc::Status {
      if (grpc::Status c = CheckJobCall(request->job_id(), request->attempt_token()); !c.ok())
        return c;
      absl::StatusOr<db::Outcome> outcome;
      if (request->failed()) {
        outcome = server_.db_->ReportFailed(
            request->job_id(), request->attempt_token(),
            request->failure().empty() ? "failed (no reason given)" : request->failure());
      } else {
        absl::StatusOr<db::ResultRow> row = ToResultRow(request->result());
        if (!row.ok()) return ToGrpc(row.status());
        outcome = server_.db_->ReportDone(request->job_id(), request->attempt_token(), *row);
      }
      if (!outcome.ok()) return RefusedReport(request->job_id(), outcome.status());
      ToReportResponse(*outcome, response);
      if (*outcome != db::Outcome::kAccepted) {
        spdlog::info("server: report for job {} ignored: {}", request->job_id(),
                     db::OutcomeName(*outcome));
      } else if (request->failed()) {
        spdlog::warn("server: job {} failed: {}", request->job_id(), request->failure());
      }
      return grpc::Status::OK;
    });
  }

  grpc::Status ReturnLease(grpc::ServerContext* context, const v1::ReturnRequest* request,
                           v1::ReturnResponse* response) override {
    return Guarded(context, server_.options_.token, [&]() -> grpc::Status {
      if (grpc::Status c = CheckJobCall(request->job_id(), request->attempt_token()); !c.ok())
        return c;
      absl::StatusOr<db::Outcome> outcome =
          server_.db_->ReturnLease(request->job_id(), request->attempt_token());
      if (!outcome.ok()) return ToGrpc(outcome.status());
      ToReturnResponse(*outcome, response);
      spdlog::info("server: job {} returned ({}): {}", request->job_id(), request->reason(),
                   db::OutcomeName(*outcome));
      return grpc::Status::OK;
    });
  }

 private:
  SweepServer& server_;
};

absl::StatusOr<std::unique_ptr<SweepServer>> SweepServer::Start(const ServerOptions& options) {
  if (!(options.lease.lease_seconds >= 0.1 && options.lease.lease_seconds <= 86400)) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "--lease-seconds=%g must be in [0.1, 86400] s", options.lease.lease_seconds));
  }
  if (options.lease.max_attempts < 1 || options.lease.max_attempts > 100) {
    return absl::InvalidArgumentError(
        absl::StrFormat("--max-attempts=%d must be in [1, 100]", options.lease.max_attempts));
  }
  if (!options.clock) {
    return absl::InvalidArgumentError("ServerOptions: clock=null must be a clock (RealClock())");
  }
  const bool loopback = IsLoopback(options.listen);
  const bool tls = !options.tls_cert_path.empty() || !options.tls_key_path.empty();
  if (!loopback &&
      (options.token.empty() || options.tls_cert_path.empty() || options.tls_key_path.empty())) {
    return absl::FailedPreconditionError(absl::StrFormat(
        "--listen=%s is beyond loopback: it needs --token-file, --tls-cert and --tls-key",
        options.listen));
  }
  std::shared_ptr<grpc::ServerCredentials> credentials = grpc::InsecureServerCredentials();
  if (tls) {
    if (options.tls_cert_path.empty() || options.tls_key_path.empty()) {
      return absl::InvalidArgumentError("--tls-cert and --tls-key: give both or neither");
    }
    absl::StatusOr<std::string> cert = crosscut::ReadPemFile(options.tls_cert_path, "--tls-cert");
    if (!cert.ok()) return cert.status();
    absl::StatusOr<std::string> key = crosscut::ReadPemFile(options.tls_key_path, "--tls-key");
    if (!key.ok()) return key.status();
    grpc::SslServerCredentialsOptions ssl;
    ssl.pem_key_cert_pairs.push_back({*key, *cert});
    credentials = grpc::SslServerCredentials(ssl);
  }

  std::unique_ptr<SweepServer> server(new SweepServer());
  server->options_ = options;
  // The server is the file's only writer (docs/db.md): a second one would lease the same
  // jobs again and interleave its writes with ours. Held until the server is destroyed.
  server->since_ = UtcNow(*options.clock);
  absl::StatusOr<db::LockAttempt> lock =
      db::FileLock::TryLock(options.db_path + ".lock",
                            LockNote(options, "starting on " + options.listen, server->since_));
  if (!lock.ok()) {
    return absl::UnavailableError(absl::StrFormat("results db: %s", lock.status().message()));
  }
  if (!lock->lock) {
    return absl::FailedPreconditionError(absl::StrFormat(
        "results db: %s is held by another %s; stop it or use --db OTHER", options.db_path,
        lock->holder.empty() ? "process (its lock file " + options.db_path + ".lock has no note)"
                             : lock->holder));
  }
  server->lock_ = std::move(lock->lock);
  absl::StatusOr<std::unique_ptr<db::ResultsDb>> db = db::ResultsDb::Open(
      options.db_path, [clock = options.clock] { return clock->UnixNow(); },
      db::OpenOptions{options.max_db_mib});
  if (!db.ok()) return db.status();
  server->db_ = std::move(*db);
  server->db_->set_reuse_kernel(dem::scenario::KernelVersion());
  // Leases of a previous life stand: their workers may still be running and heartbeat.
  // Those that expired while the server was down go back to the queue now.
  if (absl::StatusOr<int> n = server->db_->ExpireLeases(options.lease); n.ok() && *n > 0) {
    spdlog::info("server: {} expired leases re-queued on start", *n);
  }
  if (absl::Status s = EnsurePaperModelVersion(*server->db_); !s.ok()) return s;
  server->sweeps_ = std::make_unique<SweepsService>(*server);
  server->workers_ = std::make_unique<WorkersService>(*server);
  server->loop_ = MakeLoopService(*server->db_, options.token);

  grpc::EnableDefaultHealthCheckService(true);
  grpc::ServerBuilder builder;
  // gRPC sets SO_REUSEPORT by default: a second server on our port would then start and
  // take half the clients, to another database. Off, it fails to bind instead.
  builder.AddChannelArgument(GRPC_ARG_ALLOW_REUSEPORT, 0);
  builder.AddListeningPort(options.listen, credentials, &server->port_);
  builder.RegisterService(server->sweeps_.get());
  builder.RegisterService(server->workers_.get());
  builder.RegisterService(server->loop_.get());
  server->server_ = builder.BuildAndStart();
  if (!server->server_ || server->port_ == 0) {
    const std::string why = WhyCannotListen(options.listen);
    return absl::UnavailableError(
        absl::StrFormat("server: cannot listen on %s: %s", options.listen,
                        why.empty() ? "gRPC could not bind it (its log above says why)" : why));
  }
  server->server_->GetHealthCheckService()->SetServingStatus(true);
  if (absl::Status s = server->lock_->SetNote(
          LockNote(options, "listening on " + server->address(), server->since_));
      !s.ok()) {
    spdlog::warn("server: {}", std::string(s.message()));  // the lock holds; its note is stale
  }
  server->reaper_ = std::thread([s = server.get()] {
    while (!s->stopping_) {
      s->options_.clock->SleepFor(s->options_.reap_interval_s, [s] { return s->stopping_.load(); });
      if (s->stopping_) break;
      absl::StatusOr<int> n = s->db_->ExpireLeases(s->options_.lease);
      if (!n.ok())
        spdlog::error("server: lease expiry: {}", n.status().ToString());
      else if (*n > 0)
        spdlog::warn("server: {} expired leases re-queued or failed", *n);
    }
  });
  spdlog::info("server: listening on {} (port {}), db {}, {}{}", options.listen, server->port_,
               options.db_path, tls ? "TLS" : "plaintext",
               options.token.empty() ? "" : ", bearer token required");
  return server;
}

std::string SweepServer::address() const {
  const size_t colon = options_.listen.rfind(':');
  return options_.listen.substr(0, colon) + ":" + std::to_string(port_);
}

void SweepServer::Shutdown() {
  if (stopping_.exchange(true)) return;
  // gRPC's deadline: real time, whatever the injected clock says.
  if (server_) server_->Shutdown(std::chrono::system_clock::now() + std::chrono::seconds(2));
  if (reaper_.joinable()) reaper_.join();
}

void SweepServer::Wait() {
  if (server_) server_->Wait();
}

SweepServer::~SweepServer() { Shutdown(); }

}  // namespace crosscut
