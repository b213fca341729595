// Do clients watching a large sweep starve the workers? A server (in-process, over gRPC on
// loopback) holds a sweep of 10 000 queued jobs; worker threads lease and report the jobs
// of another sweep as fast as they can (no simulation) and time every lease call. Phases alternate
// without and with 50 clients each watching the sweep (WatchSweep streams, as `crosscut watch`
// does), so that both are measured in one run on the same, shared machine. Prints the
// lease latency's p50, p99 and maximum per phase and the jobs turned over per second.
// docs/reliability.md has the figures.
//
// Run: build/bench/crosscut_load [--jobs 10000] [--watchers 50] [--phase-seconds 5]
#include <grpcpp/grpcpp.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <filesystem>
#include <iostream>
#include <mutex>
#include <thread>
#include <vector>

#include "CLI/CLI.hpp"
#include "absl/strings/str_format.h"
#include "crosscut.grpc.pb.h"
#include "server/sweep_server.h"
#include "spdlog/spdlog.h"

namespace {

using namespace crosscut;
using Clock = std::chrono::steady_clock;

// Jobs for the workers to lease and report: more than four phases take at ~500 jobs/s.
constexpr int kWorkJobs = 40000;

std::string DropSweep(int jobs) {
  std::string levels;
  for (int k = 0; k < jobs / 100; ++k)
    levels += absl::StrFormat("%s%g", k ? ", " : "", 0.001 * (k + 1));
  return "scenario: sphere_drop\nreplicates: 100\ndesign: {factors: {drop_height_m: [" + levels +
         "]}}\n";
}

v1::JobResult Observables() {
  v1::JobResult result;
  (*result.mutable_observables())["restitution"] = 0.5;
  (*result.mutable_observables())["rebound_height_m"] = 0.005;
  return result;
}

struct Phase {
  std::string name;
  int watchers = 0;
  std::vector<double> lease_ms;
  int64_t reports = 0;
  double seconds = 0;
};

double Percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<size_t>(p * static_cast<double>(v.size())))];
}

// Worker threads leasing and reporting until `stop`; every lease call's latency in `phase`.
void Work(const std::shared_ptr<grpc::Channel>& channel, int threads, Phase& phase,
          const std::atomic<bool>& stop) {
  std::mutex mutex;
  std::vector<std::thread> pool;
  std::atomic<int64_t> reports{0};
  for (int t = 0; t < threads; ++t) {
    pool.emplace_back([&, t] {
      auto stub = v1::Workers::NewStub(channel);
      const v1::JobResult result = Observables();
      std::vector<double> mine;
      while (!stop) {
        v1::LeaseRequest request;
        request.set_worker(absl::StrFormat("load:%d", t));
        v1::LeaseResponse lease;
        grpc::ClientContext context;
        const auto start = Clock::now();
        const grpc::Status s = stub->LeaseJob(&context, request, &lease);
        mine.push_back(std::chrono::duration<double, std::milli>(Clock::now() - start).count());
        if (!s.ok() || !lease.granted()) {
          spdlog::error("crosscut_load: no lease ({}): the workers' queue ran dry",
                        s.error_message());
          break;
        }
        v1::ReportRequest report;
        report.set_job_id(lease.job_id());
        report.set_attempt_token(lease.attempt_token());
        *report.mutable_result() = result;
        v1::ReportResponse response;
        grpc::ClientContext report_context;
        if (stub->ReportResult(&report_context, report, &response).ok()) ++reports;
      }
      std::lock_guard lock(mutex);
      phase.lease_ms.insert(phase.lease_ms.end(), mine.begin(), mine.end());
    });
  }
  for (std::thread& t : pool) t.join();
  phase.reports = reports;
}

// `count` clients each watching the sweep until `stop`.
std::vector<std::thread> Watch(const std::shared_ptr<grpc::Channel>& channel, int count,
                               int64_t sweep,
                               std::vector<std::unique_ptr<grpc::ClientContext>>& contexts) {
  std::vector<std::thread> watchers;
  for (int k = 0; k < count; ++k) {
    contexts.push_back(std::make_unique<grpc::ClientContext>());
    grpc::ClientContext* context = contexts.back().get();
    watchers.emplace_back([channel, context, sweep] {
      auto stub = v1::Sweeps::NewStub(channel);
      v1::SweepRef ref;
      ref.set_sweep_id(sweep);
      auto reader = stub->WatchSweep(context, ref);
      v1::SweepStatus status;
      while (reader->Read(&status)) {
      }
      reader->Finish().IgnoreError();
    });
  }
  return watchers;
}

void RunPhase(const std::shared_ptr<grpc::Channel>& channel, int64_t sweep, int worker_threads,
              double seconds, Phase& phase) {
  std::vector<std::unique_ptr<grpc::ClientContext>> contexts;
  std::vector<std::thread> watchers = Watch(channel, phase.watchers, sweep, contexts);
  std::this_thread::sleep_for(std::chrono::milliseconds(500));  // every watch under way
  std::atomic<bool> stop{false};
  const auto start = Clock::now();
  std::thread timer([&] {
    std::this_thread::sleep_for(std::chrono::duration<double>(seconds));
    stop = true;
  });
  Work(channel, worker_threads, phase, stop);
  phase.seconds = std::chrono::duration<double>(Clock::now() - start).count();
  timer.join();
  for (auto& context : contexts) context->TryCancel();
  for (std::thread& t : watchers) t.join();
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"crosscut_load: the workers' lease latency with and without clients watching"};
  int jobs = 10000, watchers = 50, worker_threads = 2;
  double phase_seconds = 5.0;
  std::string format = "table";
  app.add_option("--jobs", jobs, "queued jobs (a multiple of 100)")->check(CLI::Range(100, 100000));
  app.add_option("--watchers", watchers, "clients watching the sweep")->check(CLI::Range(0, 1000));
  app.add_option("--workers", worker_threads, "worker threads leasing")->check(CLI::Range(1, 64));
  app.add_option("--phase-seconds", phase_seconds, "length of each phase, s")
      ->check(CLI::Range(0.5, 600.0));
  app.add_option("--format", format, "table or json")->check(CLI::IsMember({"table", "json"}));
  CLI11_PARSE(app, argc, argv);
  spdlog::set_level(spdlog::level::warn);
  const std::filesystem::path path = std::filesystem::temp_directory_path() /
                                     ("crosscut_load_" + std::to_string(::getpid()) + ".db");
  ServerOptions options;
  options.db_path = path.string();
  options.limits.max_jobs = std::max(jobs, kWorkJobs);
  absl::StatusOr<std::unique_ptr<SweepServer>> server = SweepServer::Start(options);
  if (!server.ok()) {
    std::cerr << "crosscut_load: " << server.status().message() << "\n";
    return 1;
  }
  auto channel = grpc::CreateChannel((*server)->address(), grpc::InsecureChannelCredentials());
  // The workers' sweep first (the oldest queued jobs are leased first), then the watched
  // one: its `jobs` stay queued all along, and every watcher's poll counts them.
  auto sweeps = v1::Sweeps::NewStub(channel);
  v1::SubmitSweepResponse submitted;
  for (const int size : {kWorkJobs, jobs}) {
    v1::SubmitSweepRequest request;
    request.set_spec_yaml(DropSweep(size));
    grpc::ClientContext context;
    if (grpc::Status s = sweeps->SubmitSweep(&context, request, &submitted); !s.ok()) {
      std::cerr << "crosscut_load: submit: " << s.error_message() << "\n";
      return 1;
    }
  }
  // Interleaved: quiet, watched, quiet, watched, so drift in the machine's load shows.
  std::vector<Phase> phases;
  for (int k = 0; k < 4; ++k) {
    Phase& phase = phases.emplace_back();
    phase.watchers = k % 2 == 1 ? watchers : 0;
    phase.name = absl::StrFormat("%d watching", phase.watchers);
    RunPhase(channel, submitted.sweep_id(), worker_threads, phase_seconds, phase);
  }
  if (format == "json") {
    std::cout << "{\"jobs\": " << jobs << ", \"worker_threads\": " << worker_threads
              << ", \"phases\": [";
  } else {
    std::cout << absl::StrFormat("%d jobs queued, %d worker threads leasing and reporting\n", jobs,
                                 worker_threads);
    std::cout << absl::StrFormat("%-12s %8s %10s %10s %10s %10s\n", "phase", "leases", "p50 ms",
                                 "p99 ms", "max ms", "jobs/s");
  }
  for (size_t k = 0; k < phases.size(); ++k) {
    const Phase& p = phases[k];
    const double p50 = Percentile(p.lease_ms, 0.50), p99 = Percentile(p.lease_ms, 0.99),
                 max = Percentile(p.lease_ms, 1.0), rate = p.reports / p.seconds;
    if (format == "json") {
      std::cout << absl::StrFormat(
          "%s{\"watchers\": %d, \"leases\": %d, \"p50_ms\": %.3f, \"p99_ms\": %.3f, \"max_ms\": "
          "%.3f, "
          "\"jobs_per_s\": %.1f}",
          k ? ", " : "", p.watchers, p.lease_ms.size(), p50, p99, max, rate);
    } else {
      std::cout << absl::StrFormat("%-12s %8d %10.2f %10.2f %10.2f %10.1f\n", p.name,
                                   p.lease_ms.size(), p50, p99, max, rate);
    }
  }
  if (format == "json") std::cout << "]}\n";
  server->reset();
  for (const char* suffix : {"", "-wal", "-shm", ".lock"})
    std::filesystem::remove(path.string() + suffix);
  return 0;
}
