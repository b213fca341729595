#include "worker/worker.h"

#include <grpcpp/grpcpp.h>
#include <unistd.h>

#include <chrono>
#include <condition_variable>
#include <fstream>
#include <limits>
#include <map>
#include <mutex>
#include <optional>
#include <sstream>
#include <stop_token>
#include <thread>
#include <vector>

#include "absl/strings/str_format.h"
#include "crosscut.grpc.pb.h"
#include "proto/credentials.h"
#include "proto/unreachable.h"
#include "server/convert.h"
#include "spdlog/spdlog.h"
#include "worker/job_runner.h"

namespace crosscut {
namespace {

// Waits `seconds` on `clock`, or less if `stop` becomes true.
void Sleep(Clock& clock, double seconds, const std::atomic<bool>& stop) {
  clock.SleepFor(seconds, [&stop] { return stop.load(); });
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

// Why a job stops before its end; a stopping worker returns the lease, a lost one is gone.
constexpr char kLeaseLost[] = "lease lost";
constexpr char kWorkerStopping[] = "worker stopping";

// How one slot reaches the server: its stub, its name in the server's tables, the token,
// and the clock it waits on.
struct SlotLink {
  std::unique_ptr<v1::Workers::Stub> server;
  std::string me;  // host:pid:slot
  std::string token;
  Clock& clock;

  // A context for one call, due `seconds` from now (gRPC's deadlines are real time), with
  // the bearer token if there is one.
  std::unique_ptr<grpc::ClientContext> Context(double seconds) const {
    auto context = std::make_unique<grpc::ClientContext>();
    context->set_deadline(std::chrono::system_clock::now() +
                          std::chrono::microseconds(int64_t(seconds * 1e6)));
    if (!token.empty()) context->AddMetadata(kAuthorizationMetadataKey, BearerMetadataValue(token));
    return context;
  }
};

enum class LeaseAnswer { kGranted, kTryAgain, kRefused };

// Asks the server for jobs, one call at a time. An empty queue is asked again after
// `idle_poll_s`; a server that is away (restarting, busy) after a backoff that doubles
// from 0.1 s to 5 s, with one warning until it is back; a refusal ends the slot.
class LeaseAsker {
 public:
  LeaseAsker(const SlotLink& link, const std::string& address, double idle_poll_s)
      : link_(link), address_(address), idle_poll_s_(idle_poll_s) {}

  LeaseAnswer Ask(const std::atomic<bool>& stop, v1::LeaseResponse* lease) {
    v1::LeaseRequest request;
    request.set_worker(link_.me);
    grpc::Status status = link_.server->LeaseJob(link_.Context(10).get(), request, lease);
    if (!status.ok()) {
      if (!Transient(status)) {
        spdlog::error("worker {}: the server refuses us: {} ({})", link_.me, status.error_message(),
                      static_cast<int>(status.error_code()));
        return LeaseAnswer::kRefused;
      }
      if (!server_away_) {
        spdlog::warn("worker {}: {}; retrying; {}", link_.me,
                     UnreachableServer(address_, status.error_message()),
                     StartServerHint(address_));
      }
      server_away_ = true;
      Sleep(link_.clock, backoff_, stop);
      backoff_ = std::min(5.0, backoff_ * 2);
      return LeaseAnswer::kTryAgain;
    }
    if (server_away_) spdlog::info("worker {}: server back", link_.me);
    server_away_ = false;
    backoff_ = 0.1;
    if (!lease->granted()) {
      Sleep(link_.clock, idle_poll_s_, stop);
      return LeaseAnswer::kTryAgain;
    }
    return LeaseAnswer::kGranted;
  }

 private:
  const SlotLink& link_;
  const std::string& address_;
  const double idle_poll_s_;
  double backoff_ = 0.1;
  bool server_away_ = false;
};

// Beats beside a running job, every quarter of its lease (0.05 s to 5 s): sends the
// job's progress and notes when the server answers that the job must stop.
class Heartbeat {
 public:
  Heartbeat(const std::shared_ptr<grpc::Channel>& channel, const SlotLink& link,
            const v1::LeaseResponse& lease)
      : beat_(std::clamp(lease.lease_seconds() / 4.0, 0.05, 5.0)),
        thread_([this, channel, &link, &lease] { Beat(channel, link, lease); }) {}
  ~Heartbeat() { Stop(); }

  // Returns once the last beat is over.
  void Stop() {
    finished_ = true;
    if (thread_.joinable()) thread_.join();
  }
  void set_progress(double fraction) { progress_ = fraction; }
  bool lease_lost() const { return lease_lost_; }

 private:
  void Beat(const std::shared_ptr<grpc::Channel>& channel, const SlotLink& link,
            const v1::LeaseResponse& lease) {
    auto server = v1::Workers::NewStub(channel);
    while (link.clock.SleepFor(beat_, [this] { return finished_.load(); })) {
      v1::HeartbeatRequest request;
      request.set_job_id(lease.job_id());
      request.set_attempt_token(lease.attempt_token());
      request.set_progress(std::clamp(progress_.load(), 0.0, 1.0));
      v1::HeartbeatResponse response;
      grpc::Status s = server->Heartbeat(link.Context(5).get(), request, &response);
      if (s.ok() && !response.keep_running()) {
        // Once stopped (the report taken), a beat that crossed the report says nothing new.
        if (!finished_) {
          spdlog::warn("worker {}: job {} stopped: {}", link.me, lease.job_id(), response.reason());
        }
        lease_lost_ = true;
      }
    }
  }

  const double beat_;  // s between beats
  std::atomic<double> progress_{0.0};
  std::atomic<bool> lease_lost_{false};
  std::atomic<bool> finished_{false};
  std::thread thread_;  // last: it starts once the members above are ready
};

// What running a leased job came to: its result, or why it stopped before its end.
struct JobOutcome {
  absl::StatusOr<v1::JobResult> result;
  std::optional<std::string> aborted;  // kLeaseLost, kWorkerStopping
};

// Runs a leased job with a heartbeat beside it. It stops early when the server takes the
// lease away, or when the worker stops and is not to finish its jobs.
JobOutcome RunLeased(const SlotLink& link, const v1::LeaseResponse& lease, Heartbeat& heartbeat,
                     const WorkerOptions& options, const std::atomic<bool>& stop) {
  JobOutcome outcome;
  spdlog::info("worker {}: job {} {}", link.me, lease.job_id(), SpecLine(lease.spec()));
  // Asked at a progress report, as the run checks its stop token right after each one;
  // the first reason wins. A job asked to stop is not reported, even if it got to its end
  // (its report would be stale, or its lease is being returned).
  std::stop_source cancel;
  outcome.result = RunJob(
      lease.spec(), options.threads,
      [&](double f) {
        heartbeat.set_progress(f);
        if (outcome.aborted) return;
        if (heartbeat.lease_lost()) {
          outcome.aborted = kLeaseLost;
        } else if (stop && !options.finish_on_stop) {
          outcome.aborted = kWorkerStopping;
        }
        if (outcome.aborted) cancel.request_stop();
      },
      cancel.get_token());
  heartbeat.set_progress(1.0);
  return outcome;
}

// Gives the lease of an unfinished job back, so that the job is queued again at once.
void ReturnLease(const SlotLink& link, const v1::LeaseResponse& lease, const std::string& reason,
                 WorkerStats& stats) {
  v1::ReturnRequest request;
  request.set_job_id(lease.job_id());
  request.set_attempt_token(lease.attempt_token());
  request.set_reason(reason);
  v1::ReturnResponse response;
  grpc::Status s = link.server->ReturnLease(link.Context(5).get(), request, &response);
  ++stats.returned;
  spdlog::info("worker {}: job {} returned to the queue{}", link.me, lease.job_id(),
               s.ok() ? "" : " (server away: its lease will expire)");
}

// Counts and logs how the server took a report.
void CountReportAnswer(const SlotLink& link, const v1::LeaseResponse& lease,
                       const absl::StatusOr<v1::JobResult>& result,
                       const v1::ReportResponse& response, double start, WorkerStats& stats) {
  if (!response.accepted()) {
    ++stats.ignored;
    spdlog::warn("worker {}: report of job {} ignored: {}", link.me, lease.job_id(),
                 response.reason());
  } else if (result.ok()) {
    ++stats.done;
    spdlog::info("worker {}: job {} done in {:.1f} s", link.me, lease.job_id(),
                 link.clock.Now() - start);
  } else {
    ++stats.failed;
    spdlog::error("worker {}: job {} failed: {}", link.me, lease.job_id(),
                  result.status().ToString());
  }
}

// Reports a finished job, its result or its failure. A finished result is worth waiting
// for: retry while the server is away (restarting) or cannot store it (a full disk), with
// the heartbeat beside it keeping the lease ours; give up when the lease is lost, or a
// minute after a stop.
void Report(const SlotLink& link, const v1::LeaseResponse& lease,
            const absl::StatusOr<v1::JobResult>& result, Heartbeat& heartbeat, double start,
            const std::atomic<bool>& stop, WorkerStats& stats) {
  const v1::ReportRequest report = ToReportRequest(lease.job_id(), lease.attempt_token(), result);
  const double give_up = std::numeric_limits<double>::infinity();
  double stop_deadline = give_up;
  double backoff = 0.1;
  while (true) {
    v1::ReportResponse response;
    grpc::Status s = link.server->ReportResult(link.Context(10).get(), report, &response);
    if (s.ok()) {
      heartbeat.Stop();
      return CountReportAnswer(link, lease, result, response, start, stats);
    }
    if (!Transient(s)) {
      spdlog::error("worker {}: report of job {} refused: {}", link.me, lease.job_id(),
                    s.error_message());
      return;
    }
    if (backoff == 0.1) {
      spdlog::warn("worker {}: report of job {} not taken yet: {}; retrying", link.me,
                   lease.job_id(), s.error_message());
    }
    if (heartbeat.lease_lost()) {
      spdlog::error("worker {}: job {}'s lease was lost while its report waited; result dropped",
                    link.me, lease.job_id());
      return;
    }
    if (stop && stop_deadline == give_up) stop_deadline = link.clock.Now() + 60.0;
    if (link.clock.Now() > stop_deadline) {
      spdlog::error("worker {}: server away; job {}'s result is lost (its lease will expire)",
                    link.me, lease.job_id());
      return;
    }
    link.clock.SleepFor(backoff, nullptr);
    backoff = std::min(5.0, backoff * 2);
  }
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
  if (!o.clock) {
    return absl::InvalidArgumentError("WorkerOptions: clock=null must be a clock (RealClock())");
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
  last_activity_ = options_.clock->Now();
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
  const SlotLink link{v1::Workers::NewStub(channel_), absl::StrFormat("%s:%d", options_.name, slot),
                      options_.token, *options_.clock};
  LeaseAsker asker(link, options_.server, options_.idle_poll_s);
  while (!stop) {
    if (options_.exit_when_idle_s > 0 &&
        options_.clock->Now() - last_activity_ > options_.exit_when_idle_s) {
      spdlog::info("worker {}: idle for {:.1f} s, leaving", link.me, options_.exit_when_idle_s);
      return;
    }
    v1::LeaseResponse lease;
    const LeaseAnswer answer = asker.Ask(stop, &lease);
    if (answer == LeaseAnswer::kRefused) return;
    if (answer == LeaseAnswer::kTryAgain) continue;
    last_activity_ = options_.clock->Now();
    const double start = options_.clock->Now();
    // The heartbeat lasts until the report is taken: the lease stays ours while it waits.
    Heartbeat heartbeat(channel_, link, lease);
    JobOutcome outcome = RunLeased(link, lease, heartbeat, options_, stop);
    last_activity_ = options_.clock->Now();
    if (outcome.aborted) {
      heartbeat.Stop();
      if (*outcome.aborted == kWorkerStopping) ReturnLease(link, lease, *outcome.aborted, stats_);
      continue;
    }
    Report(link, lease, outcome.result, heartbeat, start, stop, stats_);
    heartbeat.Stop();
  }
}

}  // namespace crosscut
