// Lease-to-report throughput of the sweep server over gRPC on loopback: each iteration
// leases a job and reports a five-group result, as a worker does, so the figure is the
// server's job turnover with no simulation in it (the target is 500 jobs/s).
// Run: build/bench/crosscut_service_bench
#include <benchmark/benchmark.h>
#include <grpcpp/grpcpp.h>

#include <filesystem>
#include <thread>

#include "crosscut.grpc.pb.h"
#include "server/sweep_server.h"

namespace {

using namespace crosscut;

struct Fixture {
  std::filesystem::path path;
  std::unique_ptr<SweepServer> server;
  std::shared_ptr<grpc::Channel> channel;

  explicit Fixture(int jobs) {
    path = std::filesystem::temp_directory_path() /
           ("crosscut_service_bench_" + std::to_string(::getpid()) + ".db");
    Remove();
    ServerOptions options;
    options.db_path = path.string();
    options.limits.max_jobs = jobs;
    server = std::move(*SweepServer::Start(options));
    channel = grpc::CreateChannel(server->address(), grpc::InsecureChannelCredentials());
    auto sweeps = v1::Sweeps::NewStub(channel);
    v1::SubmitSweepRequest request;
    // Enough jobs that no iteration finds the queue empty.
    request.set_spec_yaml(
        "scenario: sphere_drop\nreplicates: 100\ndesign: {factors: {drop_height_m: [" +
        [&] {
          std::string levels;
          for (int k = 0; k < jobs / 100; ++k)
            levels += (k ? ", " : "") + std::to_string(0.001 * (k + 1));
          return levels;
        }() +
        "]}}\n");
    v1::SubmitSweepResponse response;
    grpc::ClientContext context;
    if (!sweeps->SubmitSweep(&context, request, &response).ok()) std::abort();
  }
  ~Fixture() {
    server.reset();
    Remove();
  }
  void Remove() {
    for (const char* suffix : {"", "-wal", "-shm", ".lock"})
      std::filesystem::remove(path.string() + suffix);
  }
};

v1::JobResult FiveGroups() {
  v1::JobResult result;
  for (double d : {15.0, 13.3, 10.0, 6.3, 2.5}) {
    v1::GroupTally* g = result.add_groups();
    g->set_diameter_mm(d);
    g->set_lot_mass_kg(1.0);
    g->set_lot_count(100);
    g->set_sample_mass_kg(0.1);
    g->set_sample_count(10);
  }
  return result;
}

Fixture* g_fixture = nullptr;

void LeaseAndReport(benchmark::State& state) {
  auto workers_api = v1::Workers::NewStub(
      grpc::CreateChannel(g_fixture->server->address(), grpc::InsecureChannelCredentials()));
  const v1::JobResult result = FiveGroups();
  for (auto _ : state) {
    v1::LeaseRequest lease_request;
    lease_request.set_worker("bench");
    v1::LeaseResponse lease;
    grpc::ClientContext c1;
    if (!workers_api->LeaseJob(&c1, lease_request, &lease).ok() || !lease.granted()) {
      state.SkipWithError("lease failed");
      break;
    }
    v1::ReportRequest report;
    report.set_job_id(lease.job_id());
    report.set_attempt_token(lease.attempt_token());
    *report.mutable_result() = result;
    v1::ReportResponse response;
    grpc::ClientContext c2;
    if (!workers_api->ReportResult(&c2, report, &response).ok() || !response.accepted()) {
      state.SkipWithError("report failed");
      break;
    }
  }
  // Summed over the threads: the server's total turnover.
  state.counters["jobs_per_s"] =
      benchmark::Counter(double(state.iterations()), benchmark::Counter::kIsRate);
}

}  // namespace

// One worker slot, and four at once (the four workers), against one server.
BENCHMARK(LeaseAndReport)->UseRealTime()->MinTime(3.0);
BENCHMARK(LeaseAndReport)->UseRealTime()->MinTime(3.0)->Threads(4);

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  Fixture fixture(200000);
  g_fixture = &fixture;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
