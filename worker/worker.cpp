#include "worker/worker.h"

#include <grpcpp/grpcpp.h>
#include <unistd.h>

#include <chrono>
#include <condition_variable>
#include <fstream>
#include <mutex>
#include <sstream>
#include <thread>
#include <vector>

#include "absl/strings/str_format.h"
#include "crosscut.grpc.pb.h"
#include "proto/credentials.h"
#include "proto/unreachable.h"
#include "spdlog/spdlog.h"
#include "worker/job_runner.h"

namespace crosscut {
namespace {

double Now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

void Sleep(double seconds, const std::atomic<bool>& stop) {
  const double end = Now() + seconds;
  while (!stop && Now() < end) std::this_thread::sleep_for(std::chrono::milliseconds(20));
}

// A call that may be retried: the server is away or busy, not refusing us.
bool Transient(const grpc::Status& s) {
  return s.error_code() == grpc::StatusCode::UNAVAILABLE ||
         s.error_code() == grpc::StatusCode::DEADLINE_EXCEEDED ||
         s.error_code() == grpc::StatusCode::RESOURCE_EXHAUSTED ||
         s.error_code() == grpc::StatusCode::ABORTED;
}

std::string SpecLine(const v1::JobSpec& spec) {
  std::string s = spec.scenario();
  std::map<std::string, double> sorted(spec.parameters().begin(), spec.parameters().end());
  for (const auto& [k, v] : sorted) s += absl::StrFormat(" %s=%g", k, v);
  return s + absl::StrFormat(" %s seed %d", spec.scale(), spec.seed());
}

}  // namespace

absl::Status Worker::Validate(const WorkerOptions& o) {
  if (o.server.empty()) return absl::InvalidArgumentError("--server: must name host:port");
  if (o.jobs < 1 || o.jobs > 256) {
    return absl::InvalidArgumentError(absl::StrFormat("--jobs=%d must be in [1, 256]", o.jobs));
  }
  if (o.threads < 1 || o.threads > 1024) {
    return absl::InvalidArgumentError(
        absl::StrFormat("--threads=%d must be in [1, 1024]", o.threads));
  }
  if (o.exit_when_idle_s < 0) {
    return absl::InvalidArgumentError(
        absl::StrFormat("--exit-when-idle=%g must be >= 0 s (0 = never)", o.exit_when_idle_s));
  }
  return absl::OkStatus();
}

Worker::Worker(WorkerOptions options) : options_(std::move(options)) {
  if (options_.name.empty()) {
    char host[256] = {0};
    gethostname(host, sizeof host - 1);
    options_.name = absl::StrFormat("%s:%d", host, getpid());
  }
  std::shared_ptr<grpc::ChannelCredentials> credentials = grpc::InsecureChannelCredentials();
  if (!options_.tls_root_pem.empty()) {
    grpc::SslCredentialsOptions ssl;
    ssl.pem_root_certs = options_.tls_root_pem;
    credentials = grpc::SslCredentials(ssl);
  }
  grpc::ChannelArguments args;
  args.SetInt(GRPC_ARG_MAX_RECONNECT_BACKOFF_MS, 2000);
  args.SetInt(GRPC_ARG_INITIAL_RECONNECT_BACKOFF_MS, 200);
  channel_ = grpc::CreateCustomChannel(options_.server, credentials, args);
}

Worker::~Worker() = default;

absl::Status Worker::Run(const std::atomic<bool>& stop) {
  if (absl::Status s = Validate(options_); !s.ok()) return s;
  last_activity_ = Now();
  spdlog::info("worker {}: {} job slots x {} threads, server {}", options_.name, options_.jobs,
               options_.threads, options_.server);
  std::vector<std::thread> slots;
  for (int k = 0; k < options_.jobs; ++k) slots.emplace_back([this, k, &stop] { Slot(k, stop); });
  for (std::thread& t : slots) t.join();
  spdlog::info("worker {}: stopped; {} done, {} failed, {} returned, {} reports ignored",
               options_.name, stats_.done.load(), stats_.failed.load(), stats_.returned.load(),
               stats_.ignored.load());
  return absl::OkStatus();
}

void Worker::Slot(int slot, const std::atomic<bool>& stop) {
  auto server = v1::Workers::NewStub(channel_);
  const std::string me = absl::StrFormat("%s:%d", options_.name, slot);
  auto context_for = [this](double seconds) {
    auto context = std::make_unique<grpc::ClientContext>();
    context->set_deadline(std::chrono::system_clock::now() +
                          std::chrono::microseconds(int64_t(seconds * 1e6)));
    if (!options_.token.empty()) context->AddMetadata(kAuthorizationMetadataKey, BearerMetadataValue(options_.token));
    return context;
  };
  double backoff = 0.1;
  bool server_away = false;
  while (!stop) {
    if (options_.exit_when_idle_s > 0 && Now() - last_activity_ > options_.exit_when_idle_s) {
      spdlog::info("worker {}: idle for {:.1f} s, leaving", me, options_.exit_when_idle_s);
      return;
    }
    v1::LeaseRequest lease_request;
    lease_request.set_worker(me);
    v1::LeaseResponse lease;
    grpc::Status status = server->LeaseJob(context_for(10).get(), lease_request, &lease);
    if (!status.ok()) {
      if (!Transient(status)) {
        spdlog::error("worker {}: the server refuses us: {} ({})", me, status.error_message(),
                      static_cast<int>(status.error_code()));
        return;
      }
      if (!server_away) {
        spdlog::warn("worker {}: {}; retrying; {}", me,
                     UnreachableServer(options_.server, status.error_message()),
                     StartServerHint(options_.server));
      }
      server_away = true;
      Sleep(backoff, stop);
      backoff = std::min(5.0, backoff * 2);
      continue;
    }
    if (server_away) spdlog::info("worker {}: server back", me);
    server_away = false;
    backoff = 0.1;
    if (!lease.granted()) {
      Sleep(options_.idle_poll_s, stop);
      continue;
    }
    last_activity_ = Now();

    // The job, with a heartbeat beside it.
    std::atomic<double> progress{0.0};
    std::atomic<bool> lease_lost{false};
    std::mutex m;
    std::condition_variable finished_cv;
    bool finished = false;
    const double beat = std::clamp(lease.lease_seconds() / 4.0, 0.05, 5.0);
    std::thread heartbeat([&] {
      auto heartbeat_server = v1::Workers::NewStub(channel_);
      std::unique_lock lock(m);
      while (!finished_cv.wait_for(lock, std::chrono::duration<double>(beat),
                                   [&] { return finished; })) {
        lock.unlock();
        v1::HeartbeatRequest request;
        request.set_job_id(lease.job_id());
        request.set_attempt_token(lease.attempt_token());
        request.set_progress(std::clamp(progress.load(), 0.0, 1.0));
        v1::HeartbeatResponse response;
        grpc::Status s = heartbeat_server->Heartbeat(context_for(5).get(), request, &response);
        if (s.ok() && !response.keep_running()) {
          spdlog::warn("worker {}: job {} stopped: {}", me, lease.job_id(), response.reason());
          lease_lost = true;
        }
        lock.lock();
      }
    });
    const double start = Now();
    bool aborted = false;
    std::string abort_reason;
    absl::StatusOr<v1::JobResult> result;
    spdlog::info("worker {}: job {} {}", me, lease.job_id(), SpecLine(lease.spec()));
    try {
      result = RunJob(lease.spec(), options_.threads, [&](double f) {
        progress = f;
        if (lease_lost) throw JobAborted{"lease lost"};
        if (stop && !options_.finish_on_stop) throw JobAborted{"worker stopping"};
      });
    } catch (const JobAborted& e) {
      aborted = true;
      abort_reason = e.reason;
    }
    {
      std::lock_guard lock(m);
      finished = true;
    }
    finished_cv.notify_all();
    heartbeat.join();
    last_activity_ = Now();

    if (aborted) {
      if (abort_reason == "worker stopping") {
        v1::ReturnRequest request;
        request.set_job_id(lease.job_id());
        request.set_attempt_token(lease.attempt_token());
        request.set_reason(abort_reason);
        v1::ReturnResponse response;
        grpc::Status s = server->ReturnLease(context_for(5).get(), request, &response);
        ++stats_.returned;
        spdlog::info("worker {}: job {} returned to the queue{}", me, lease.job_id(),
                     s.ok() ? "" : " (server away: its lease will expire)");
      }
      continue;
    }

    v1::ReportRequest report;
    report.set_job_id(lease.job_id());
    report.set_attempt_token(lease.attempt_token());
    if (result.ok()) {
      *report.mutable_result() = *result;
    } else {
      report.set_failed(true);
      report.set_failure(result.status().ToString());
    }
    // A finished result is worth waiting for: retry while the server is away (it may be
    // restarting). On stop, give it a minute more.
    const double give_up = std::numeric_limits<double>::infinity();
    double stop_deadline = give_up;
    double report_backoff = 0.1;
    while (true) {
      v1::ReportResponse response;
      grpc::Status s = server->ReportResult(context_for(10).get(), report, &response);
      if (s.ok()) {
        if (!response.accepted()) {
          ++stats_.ignored;
          spdlog::warn("worker {}: report of job {} ignored: {}", me, lease.job_id(),
                       response.reason());
        } else if (result.ok()) {
          ++stats_.done;
          spdlog::info("worker {}: job {} done in {:.1f} s", me, lease.job_id(), Now() - start);
        } else {
          ++stats_.failed;
          spdlog::error("worker {}: job {} failed: {}", me, lease.job_id(),
                        result.status().ToString());
        }
        break;
      }
      if (!Transient(s)) {
        spdlog::error("worker {}: report of job {} refused: {}", me, lease.job_id(),
                      s.error_message());
        break;
      }
      if (stop && stop_deadline == give_up) stop_deadline = Now() + 60.0;
      if (Now() > stop_deadline) {
        spdlog::error("worker {}: server away; job {}'s result is lost (its lease will expire)", me,
                      lease.job_id());
        break;
      }
      std::this_thread::sleep_for(std::chrono::duration<double>(report_backoff));
      report_backoff = std::min(5.0, report_backoff * 2);
    }
  }
}

}  // namespace crosscut
