// The server's RPCs in-process on loopback: bad specs and missing or wrong tokens are
// refused with a clear status and leave the database unchanged; repeated and stale
// reports are ignored.
#include "server/sweep_server.h"

#include <google/protobuf/descriptor.h>
#include <grpcpp/generic/generic_stub.h>
#include <grpcpp/grpcpp.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <thread>

#include "crosscut.grpc.pb.h"
#include "health.grpc.pb.h"
#include "tests/support/generic_call.h"

namespace crosscut {
namespace {

class SweepServerTest : public ::testing::Test {
 protected:
  // `clock`: the server's (default: the real one).
  void StartServer(const std::string& token, double lease_seconds = 30.0,
                   std::shared_ptr<Clock> clock = RealClock()) {
    db_path_ = std::filesystem::temp_directory_path() /
               ("crosscut_server_test_" + std::to_string(::getpid()) + "_" +
                ::testing::UnitTest::GetInstance()->current_test_info()->name() + ".db");
    Remove();
    ServerOptions options;
    options.db_path = db_path_.string();
    options.token = token;
    options.lease.lease_seconds = lease_seconds;
    options.reap_interval_s = 0.05;
    options.clock = std::move(clock);
    auto server = SweepServer::Start(options);
    ASSERT_TRUE(server.ok()) << server.status();
    server_ = std::move(*server);
    auto channel = grpc::CreateChannel(server_->address(), grpc::InsecureChannelCredentials());
    sweeps_ = v1::Sweeps::NewStub(channel);
    workers_ = v1::Workers::NewStub(channel);
  }
  void TearDown() override {
    server_.reset();
    Remove();
  }
  void Remove() {
    for (const char* suffix : {"", "-wal", "-shm", ".lock"})
      std::filesystem::remove(db_path_.string() + suffix);
  }
  std::unique_ptr<grpc::ClientContext> Context(const std::string& token = "") {
    auto c = std::make_unique<grpc::ClientContext>();
    c->set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(10));
    if (!token.empty()) c->AddMetadata("authorization", "Bearer " + token);
    return c;
  }
  grpc::Status Submit(const std::string& yaml, const std::string& token = "",
                      v1::SubmitSweepResponse* response = nullptr) {
    v1::SubmitSweepRequest request;
    request.set_spec_yaml(yaml);
    v1::SubmitSweepResponse ignored;
    return sweeps_->SubmitSweep(Context(token).get(), request, response ? response : &ignored);
  }
  int64_t SweepCount(const std::string& token = "") {
    v1::ListSweepsResponse list;
    EXPECT_TRUE(sweeps_->ListSweeps(Context(token).get(), {}, &list).ok());
    return list.sweeps_size();
  }
  v1::LeaseResponse Lease() {
    v1::LeaseRequest request;
    request.set_worker("test");
    v1::LeaseResponse response;
    EXPECT_TRUE(workers_->LeaseJob(Context().get(), request, &response).ok());
    return response;
  }
  v1::ReportResponse Report(const v1::LeaseResponse& lease, double lot_mass) {
    v1::ReportRequest request;
    request.set_job_id(lease.job_id());
    request.set_attempt_token(lease.attempt_token());
    v1::GroupTally* g = request.mutable_result()->add_groups();
    g->set_diameter_mm(15);
    g->set_lot_mass_kg(lot_mass);
    g->set_sample_mass_kg(lot_mass / 10);
    v1::ReportResponse response;
    EXPECT_TRUE(workers_->ReportResult(Context().get(), request, &response).ok());
    return response;
  }
  std::filesystem::path db_path_;
  std::unique_ptr<SweepServer> server_;
  std::unique_ptr<v1::Sweeps::Stub> sweeps_;
  std::unique_ptr<v1::Workers::Stub> workers_;
};

const char* kDropSweep = "scenario: sphere_drop\nreplicates: 2\n";

TEST_F(SweepServerTest, BadSpecsAreRefusedWithInvalidArgumentAndNothingIsQueued) {
  StartServer("");
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"scenario: [", "not valid YAML"},
      {"scenario: cutter\ndesign: {factors: {aperture_mm: [60, -3]}}",
       "design.factors.aperture_mm[1]"},
      {"scenario: sieve", "sweep spec:1: scenario=sieve must be one of cutter"},
      {"scenario: cutter\nreplicates: 1000", "replicates"},
  };
  for (const auto& [yaml, words] : cases) {
    grpc::Status s = Submit(yaml);
    EXPECT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT) << yaml;
    EXPECT_NE(s.error_message().find(words), std::string::npos) << s.error_message();
  }
  EXPECT_EQ(SweepCount(), 0);
  EXPECT_FALSE(Lease().granted());
}

TEST_F(SweepServerTest, MissingOrWrongTokenIsUnauthenticatedAndChangesNothing) {
  const std::string token = "0123456789abcdef-secret";
  StartServer(token);
  grpc::Status missing = Submit(kDropSweep);
  EXPECT_EQ(missing.error_code(), grpc::StatusCode::UNAUTHENTICATED);
  EXPECT_NE(missing.error_message().find("bearer token"), std::string::npos);
  EXPECT_EQ(Submit(kDropSweep, "wrong-token-of-some-length").error_code(),
            grpc::StatusCode::UNAUTHENTICATED);
  v1::LeaseRequest lease;
  lease.set_worker("intruder");
  v1::LeaseResponse response;
  EXPECT_EQ(workers_->LeaseJob(Context("nope").get(), lease, &response).error_code(),
            grpc::StatusCode::UNAUTHENTICATED);
  EXPECT_EQ(SweepCount(token), 0);
  EXPECT_TRUE(Submit(kDropSweep, token).ok());
  EXPECT_EQ(SweepCount(token), 1);
}

// Calls `method` ("/package.Service/Method") with an empty request (fields at defaults)
// and no token, and returns how the call ended.
grpc::Status CallWithoutToken(const std::shared_ptr<grpc::Channel>& channel,
                              const std::string& method) {
  grpc::GenericStub stub(channel);
  return crosscut::testing::GenericCall(stub, method, "", std::chrono::seconds(10));
}

TEST_F(SweepServerTest, EveryMethodOfEveryServiceRefusesACallWithoutTheToken) {
  StartServer("0123456789abcdef-secret");
  auto channel = grpc::CreateChannel(server_->address(), grpc::InsecureChannelCredentials());
  int methods = 0;
  // Every service the proto file declares (Sweeps, Workers, Loop), so a new one is
  // walked without a change here.
  const google::protobuf::FileDescriptor* file = google::protobuf::DescriptorPool::generated_pool()
                                                     ->FindServiceByName("crosscut.v1.Sweeps")
                                                     ->file();
  for (int s = 0; s < file->service_count(); ++s) {
    const google::protobuf::ServiceDescriptor* service = file->service(s);
    for (int k = 0; k < service->method_count(); ++k, ++methods) {
      const std::string method = "/" + service->full_name() + "/" + service->method(k)->name();
      const grpc::Status s = CallWithoutToken(channel, method);
      EXPECT_EQ(s.error_code(), grpc::StatusCode::UNAUTHENTICATED) << method;
      EXPECT_EQ(s.error_message(), "authorization: this server needs a bearer token (--token-file)")
          << method;
    }
  }
  EXPECT_GE(methods, 22);
  EXPECT_EQ(SweepCount("0123456789abcdef-secret"), 0);
}

TEST_F(SweepServerTest, RepeatedAndStaleReportsAreIgnored) {
  auto clock = std::make_shared<ManualClock>();
  StartServer("", /*lease_seconds=*/0.2, clock);
  v1::SubmitSweepResponse submitted;
  ASSERT_TRUE(Submit("scenario: sphere_drop\n", "", &submitted).ok());
  const v1::LeaseResponse stale = Lease();
  ASSERT_TRUE(stale.granted());
  // Let the lease expire unrenewed: the reaper (asleep between two passes, the clock's
  // only sleeper) wakes, re-queues the job for a new attempt and goes back to sleep.
  ASSERT_TRUE(clock->WaitForSleepers(1));
  const int64_t sleeps = clock->sleeps_begun();
  clock->Advance(0.6);
  ASSERT_TRUE(clock->WaitForSleepsBegun(sleeps + 1));
  const v1::LeaseResponse fresh = Lease();
  ASSERT_TRUE(fresh.granted());
  EXPECT_EQ(fresh.job_id(), stale.job_id());
  const v1::ReportResponse late = Report(stale, 99.0);
  EXPECT_FALSE(late.accepted());
  EXPECT_NE(late.reason().find("stale"), std::string::npos) << late.reason();
  EXPECT_TRUE(Report(fresh, 1.0).accepted());
  const v1::ReportResponse again = Report(fresh, 2.0);
  EXPECT_FALSE(again.accepted());
  EXPECT_NE(again.reason().find("already reported"), std::string::npos) << again.reason();
  v1::SweepRef ref;
  ref.set_sweep_id(submitted.sweep_id());
  v1::JobList jobs;
  ASSERT_TRUE(sweeps_->ListJobs(Context().get(), ref, &jobs).ok());
  ASSERT_EQ(jobs.jobs_size(), 1);
  EXPECT_EQ(jobs.jobs(0).state(), v1::DONE);
  EXPECT_EQ(jobs.jobs(0).attempts(), 2);
  ASSERT_EQ(jobs.jobs(0).result().groups_size(), 1);
  EXPECT_EQ(jobs.jobs(0).result().groups(0).lot_mass_kg(), 1.0);
}

// A worker holds a job by its lease's attempt token, a 128-bit random secret: a forged
// token, or a real one for another job, reports nothing, renews nothing, returns nothing.
TEST_F(SweepServerTest, AWorkerCannotReportRenewOrReturnAJobItDoesNotHold) {
  StartServer("");
  v1::SubmitSweepResponse submitted;
  ASSERT_TRUE(Submit("scenario: sphere_drop\nreplicates: 2\n", "", &submitted).ok());
  const v1::LeaseResponse held = Lease();
  ASSERT_TRUE(held.granted());
  const int64_t other_job = held.job_id() == 1 ? 2 : 1;  // queued, leased to nobody
  v1::LeaseResponse forged = held;
  forged.set_attempt_token("1-00000000000000000000000000000000");
  v1::LeaseResponse foreign = held;
  foreign.set_job_id(other_job);
  for (const v1::LeaseResponse& fake : {forged, foreign}) {
    SCOPED_TRACE(fake.job_id());
    const v1::ReportResponse report = Report(fake, 99.0);
    EXPECT_FALSE(report.accepted());
    EXPECT_NE(report.reason().find("stale attempt"), std::string::npos) << report.reason();
    v1::HeartbeatRequest beat;
    beat.set_job_id(fake.job_id());
    beat.set_attempt_token(fake.attempt_token());
    v1::HeartbeatResponse renewed;
    ASSERT_TRUE(workers_->Heartbeat(Context().get(), beat, &renewed).ok());
    EXPECT_FALSE(renewed.keep_running());
    v1::ReturnRequest give_back;
    give_back.set_job_id(fake.job_id());
    give_back.set_attempt_token(fake.attempt_token());
    v1::ReturnResponse returned;
    ASSERT_TRUE(workers_->ReturnLease(Context().get(), give_back, &returned).ok());
    EXPECT_FALSE(returned.accepted());
  }
  v1::SweepRef ref;
  ref.set_sweep_id(submitted.sweep_id());
  v1::JobList jobs;
  ASSERT_TRUE(sweeps_->ListJobs(Context().get(), ref, &jobs).ok());
  ASSERT_EQ(jobs.jobs_size(), 2);
  for (const v1::JobRecord& job : jobs.jobs()) {
    EXPECT_EQ(job.state(), job.job_id() == held.job_id() ? v1::LEASED : v1::QUEUED);
    EXPECT_FALSE(job.has_result());
  }
  EXPECT_TRUE(Report(held, 1.0).accepted());  // the holder's own report still counts
}

TEST_F(SweepServerTest, MalformedWorkerCallsAreRefusedByField) {
  StartServer("");
  v1::HeartbeatRequest beat;
  beat.set_job_id(0);
  beat.set_attempt_token("x");
  v1::HeartbeatResponse response;
  grpc::Status s = workers_->Heartbeat(Context().get(), beat, &response);
  EXPECT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(s.error_message().find("job_id=0 must be > 0"), std::string::npos);
  beat.set_job_id(1);
  beat.set_progress(1.5);
  s = workers_->Heartbeat(Context().get(), beat, &response);
  EXPECT_NE(s.error_message().find("progress=1.5 must be in [0, 1]"), std::string::npos);
  v1::ReportRequest report;
  report.set_job_id(1);
  report.set_attempt_token("x");
  report.mutable_result()->add_groups()->set_lot_mass_kg(-1);
  v1::ReportResponse r;
  s = workers_->ReportResult(Context().get(), report, &r);
  EXPECT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(s.error_message().find("result.groups[0]"), std::string::npos) << s.error_message();
  // A delimitation whose mouth account does not close is refused, naming every term.
  v1::GroupTally* g = report.mutable_result()->mutable_groups(0);
  g->set_lot_mass_kg(1.0);
  g->set_diameter_mm(15.0);
  v1::Delimitation* d = g->mutable_delimitation();
  d->set_ideal_mass_kg(0.1);
  d->set_delimited_count(9);
  d->set_ballistic_count(10);
  d->set_turned_away_at_edges_count(2);
  s = workers_->ReportResult(Context().get(), report, &r);
  EXPECT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(s.error_message().find(
                "result.groups[0].delimitation: delimited_count=9 must equal ballistic_count 10 "
                "- turned_away_at_edges_count 2 - turned_away_in_clear_count 0 + gained_count 0"),
            std::string::npos)
      << s.error_message();
  d->set_ideal_mass_kg(0.0);
  s = workers_->ReportResult(Context().get(), report, &r);
  EXPECT_NE(s.error_message().find("ideal_mass_kg=0 must be > 0"), std::string::npos)
      << s.error_message();
}

TEST_F(SweepServerTest, TheStandardHealthServiceSaysServing) {
  StartServer("0123456789abcdef-secret");
  auto health = grpc::health::v1::Health::NewStub(
      grpc::CreateChannel(server_->address(), grpc::InsecureChannelCredentials()));
  grpc::health::v1::HealthCheckRequest request;
  grpc::health::v1::HealthCheckResponse response;
  ASSERT_TRUE(health->Check(Context().get(), request, &response).ok());
  EXPECT_EQ(response.status(), grpc::health::v1::HealthCheckResponse::SERVING);
}

TEST(ServerOptions, BeyondLoopbackNeedsTokenAndTls) {
  ServerOptions options;
  options.listen = "0.0.0.0:0";
  options.db_path = (std::filesystem::temp_directory_path() / "crosscut_never_created.db").string();
  auto server = SweepServer::Start(options);
  ASSERT_FALSE(server.ok());
  EXPECT_NE(server.status().message().find("needs --token-file, --tls-cert and --tls-key"),
            std::string::npos);
  EXPECT_FALSE(std::filesystem::exists(options.db_path));
  EXPECT_TRUE(IsLoopback("127.0.0.1:50051"));
  EXPECT_TRUE(IsLoopback("localhost:1"));
  EXPECT_TRUE(IsLoopback("[::1]:5"));
  EXPECT_FALSE(IsLoopback("10.0.0.2:50051"));
}

}  // namespace
}  // namespace crosscut
