// The sweep service end to end with real processes on 127.0.0.1: crosscut-server,
// crosscut-worker and the crosscut client, and the faults the issue names: a worker
// killed mid-job, the server killed mid-sweep, a thousand short jobs over four workers.
#include <gtest/gtest.h>
#include <sqlite3.h>

#include <chrono>
#include <cstdlib>
#include <fstream>
#include <regex>

#include "tests/service/service_fixture.h"

namespace crosscut {
namespace {

using testing::Process;
using testing::ReadAll;
using testing::ServiceTest;
using testing::WaitFor;

// One seed per level: the 3-replicate preset (75 runs) is CI's main job, embedded; here the
// same 25 levels go through real server, worker and client processes.
TEST_F(ServiceTest, PaperPresetAtSmokeScaleRunsThroughServerTwoWorkersAndClient) {
  const auto start = std::chrono::steady_clock::now();
  StartServer(0);
  StartWorker("worker-a");
  StartWorker("worker-b");
  const int64_t sweep = Submit("paper", 1);
  Client({"watch", std::to_string(sweep), "--server", Address()});
  const double minutes =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() / 60;
  std::cout << "paper preset, smoke scale, 1 replicate, 2 workers x 1 thread: " << minutes << " min\n";
  EXPECT_EQ(Query("SELECT COUNT(*) FROM jobs WHERE state = 'done'"), 25);
  EXPECT_EQ(Query("SELECT COUNT(*) FROM results"), 25);
  EXPECT_EQ(Query("SELECT COUNT(*) FROM results WHERE mass_balance_ok = 1"), 25);
  // The baseline is a level of all five parameters: of its 5 jobs, 1 ran and 4 took a copy
  // of their twin's result.
  EXPECT_EQ(Query("SELECT COUNT(*) FROM results WHERE worker LIKE 'reused: job %'"), 4);
  EXPECT_EQ(Query("SELECT COUNT(DISTINCT worker) FROM results WHERE worker NOT LIKE 'reused%'"), 2);
  EXPECT_EQ(DoneLines(21), 21);
  const std::string extraction = Client(
      {"table", "extraction", std::to_string(sweep), "--server", Address(), "--format", "csv"});
  // A row per level and size group that reached the level's lot: at one seed per level
  // the coarsest group's one or two smoke particles may miss a lot.
  const int64_t extraction_rows = Query(
      "SELECT COUNT(*) FROM (SELECT DISTINCT parameter, level, group_index FROM v_job_extraction)");
  EXPECT_GE(extraction_rows, 25 * 4);
  EXPECT_EQ(Count(extraction, "\n"), 1 + extraction_rows);  // and the header
  EXPECT_EQ(Count(extraction,
                  R"(\n(aperture_mm|velocity_cm_s|cutter_angle_deg|edge_angle_deg|feed_t_h),)"),
            extraction_rows);
  const std::string bias =
      Client({"table", "bias", std::to_string(sweep), "--server", Address(), "--format", "csv"});
  EXPECT_EQ(Count(bias, "\n"), 1 + 25);
  const std::string table =
      Client({"table", "extraction", std::to_string(sweep), "--server", Address()});
  EXPECT_NE(table.find("15 mm"), std::string::npos) << table;
  Client({"export", std::to_string(sweep), "--server", Address(), "--csv", Path("export")});
  EXPECT_EQ(Count(ReadAll(Path("export/tallies.csv")), "\n"), 1 + 25 * 5);
  // Gy's two stages for every level and every size group that reached the lot.
  const int64_t level_groups_in_lot = Query(
      "SELECT COUNT(*) FROM (SELECT DISTINCT j.parameter, j.level, t.group_index FROM tallies t "
      "JOIN jobs j ON j.id = t.job_id WHERE t.lot_count > 0)");
  EXPECT_GE(level_groups_in_lot, 25 * 3);
  EXPECT_EQ(Count(ReadAll(Path("export/delimitation.csv")), "\n"), 1 + level_groups_in_lot);
  const std::string delimitation =
      Client({"table", "delimitation", std::to_string(sweep), "--server", Address()});
  EXPECT_NE(delimitation.find("Delimitation / retention"), std::string::npos) << delimitation;
}

TEST_F(ServiceTest, AWorkerKilledMidJobLosesItsLeaseAndTheJobCompletesOnce) {
  StartServer(0, {"--lease-seconds", "2"});
  const std::string spec = WriteSpec("one.yaml", "scenario: cutter\nscale: smoke\nreplicates: 1\n");
  const int64_t sweep = Submit(spec);
  StartWorker("worker-doomed");
  ASSERT_TRUE(WaitFor(
      [&] {
        return Query("SELECT COUNT(*) FROM jobs WHERE state = 'leased' AND progress > 0.1") == 1;
      },
      120))
      << workers_[0]->Log();
  workers_[0]->Kill(SIGKILL);
  StartWorker("worker-heir");
  Client({"watch", std::to_string(sweep), "--server", Address()});
  EXPECT_EQ(Query("SELECT COUNT(*) FROM results"), 1);
  EXPECT_EQ(Query("SELECT attempts FROM jobs"), 2);
  EXPECT_EQ(Query("SELECT COUNT(*) FROM results WHERE worker LIKE 'worker-heir%'"), 1);
  // Gy's delimitation travels from the kernel through worker and server into the DB for
  // every group in the lot, with the mouth's account closed.
  const int64_t groups_in_lot = Query("SELECT COUNT(*) FROM tallies WHERE lot_count > 0");
  EXPECT_GE(groups_in_lot, 3);
  EXPECT_EQ(Query("SELECT COUNT(*) FROM tallies WHERE ideal_mass_kg > 0 AND delimited_count = "
                  "ballistic_count - turned_away_at_edges_count - turned_away_in_clear_count + "
                  "gained_count"),
            groups_in_lot);
  EXPECT_EQ(Query("SELECT COUNT(*) FROM v_delimitation"), groups_in_lot);
  // The baseline's 4 D slot delimits the fines (hundreds of particles) as Q W / V says.
  EXPECT_EQ(Query("SELECT COUNT(*) FROM v_delimitation WHERE diameter_mm = 2.5 AND "
                  "delimitation_pct BETWEEN 80 AND 120"),
            1);
}

TEST_F(ServiceTest, TheServerKilledMidSweepRestartsFromItsDbAndTheTablesEqualAnUninterruptedRun) {
  const std::string spec = WriteSpec("four.yaml",
                                     "scenario: cutter\nscale: smoke\nreplicates: 2\n"
                                     "design: {factors: {aperture_mm: [45, 60]}}\n");
  // The uninterrupted run, embedded.
  const std::string reference = Client(
      {"run", spec, "--db", Path("reference.db"), "--jobs", "2", "--quiet", "--format", "csv"});
  ASSERT_NE(reference.find("extraction_mean_pct"), std::string::npos) << reference;

  StartServer(0);
  const int port = port_;
  StartWorker("worker-a");
  StartWorker("worker-b");
  const int64_t sweep = Submit(spec);
  Process watcher(CROSSCUT_CLI_BIN,
                  {"watch", std::to_string(sweep), "--server", Address(), "--quiet"},
                  Path("watch.log"));
  ASSERT_TRUE(WaitFor(
      [&] {
        return Query("SELECT COUNT(*) FROM jobs WHERE state = 'done'") >= 1 &&
               Query("SELECT COUNT(*) FROM jobs WHERE state = 'leased'") >= 1;
      },
      300));
  server_->Kill(SIGKILL);
  std::this_thread::sleep_for(std::chrono::seconds(2));
  StartServer(port);
  ASSERT_EQ(watcher.Wait(600), 0) << watcher.Log();
  EXPECT_EQ(Query("SELECT COUNT(*) FROM results"), 4);
  EXPECT_EQ(Query("SELECT COUNT(*) FROM jobs WHERE state = 'done'"), 4);
  EXPECT_EQ(DoneLines(4), 4);  // no job ran twice to completion
  const std::string restarted =
      Client({"table", "extraction", std::to_string(sweep), "--server", Address(), "--format",
              "csv"}) +
      Client({"table", "bias", std::to_string(sweep), "--server", Address(), "--format", "csv"}) +
      Client({"table", "delimitation", std::to_string(sweep), "--server", Address(), "--format",
              "csv"});
  EXPECT_EQ(restarted, reference);
}

TEST_F(ServiceTest, AThousandShortJobsOverFourWorkersAreEachDoneExactlyOnce) {
  StartServer(0);
  const std::string spec =
      WriteSpec("drops.yaml",
                "scenario: sphere_drop\nreplicates: 100\n"
                "design: {factors: {drop_height_m: [0.001, 0.002, 0.003, 0.004, 0.005, "
                "0.006, 0.007, 0.008, 0.009, 0.010]}}\n");
  const int64_t sweep = Submit(spec);
  for (const char* name : {"worker-1", "worker-2", "worker-3", "worker-4"}) StartWorker(name);
  const auto start = std::chrono::steady_clock::now();
  Client({"watch", std::to_string(sweep), "--server", Address(), "--quiet"});
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::cout << "1000 sphere_drop jobs over 4 workers: " << seconds << " s\n";
  EXPECT_EQ(Query("SELECT COUNT(*) FROM results"), 1000);
  EXPECT_EQ(Query("SELECT COUNT(*) FROM jobs WHERE state = 'done' AND attempts = 1"), 1000);
  EXPECT_EQ(Query("SELECT COUNT(DISTINCT job_id) FROM observables"), 1000);
  EXPECT_EQ(DoneLines(1000), 1000);
  EXPECT_GE(Query("SELECT COUNT(DISTINCT substr(worker, 1, 8)) FROM results"), 2);
}

// The set-up a remote sweep needs: TLS with the bearer token, for the client and the
// worker alike. The certificate is made here, self-signed for 127.0.0.1, with the
// openssl that ca-certificates brings in (scripts/setup-debian.sh).
TEST_F(ServiceTest, OverTlsWithATokenASweepRunsAndAPlaintextOrUntrustedClientIsRefused) {
  const std::string cert = Path("server.pem"), key = Path("server.key");
  const std::string make_cert =
      "openssl req -x509 -newkey rsa:2048 -nodes -days 1 -subj /CN=127.0.0.1 "
      "-addext subjectAltName=IP:127.0.0.1,DNS:localhost -keyout '" + key + "' -out '" + cert +
      "' > '" + Path("openssl.log") + "' 2>&1";
  ASSERT_EQ(std::system(make_cert.c_str()), 0) << ReadAll(Path("openssl.log"));
  std::ofstream(Path("token")) << "a-token-of-twenty-four-chars\n";
  StartServer(0, {"--tls-cert", cert, "--tls-key", key, "--token-file", Path("token")});
  EXPECT_NE(server_->Log().find("TLS"), std::string::npos) << server_->Log();
  const std::vector<std::string> secure = {"--server", Address(), "--tls-ca", cert,
                                           "--token-file", Path("token")};
  const std::string spec = WriteSpec("drops.yaml",
                                     "scenario: sphere_drop\nreplicates: 2\n"
                                     "design: {factors: {drop_height_m: [0.001, 0.002]}}\n");
  std::vector<std::string> submit = {"submit", spec};
  submit.insert(submit.end(), secure.begin(), secure.end());
  const std::string submitted = Client(submit);
  EXPECT_NE(submitted.find("1"), std::string::npos) << submitted;
  StartWorker("worker-tls", 1, {"--tls-ca", cert, "--token-file", Path("token")});
  std::vector<std::string> watch = {"watch", "1", "--quiet"};
  watch.insert(watch.end(), secure.begin(), secure.end());
  Client(watch);
  EXPECT_EQ(Query("SELECT COUNT(*) FROM results WHERE worker LIKE 'worker-tls%'"), 4);
  // Plaintext to a TLS port, and TLS that does not trust the server's certificate, reach
  // nothing; neither changes the queue.
  Client({"status", "--server", Address(), "--token-file", Path("token"), "--deadline", "3"}, 1);
  const std::string other_cert = Path("other.pem"), other_key = Path("other.key");
  const std::string make_other = "openssl req -x509 -newkey rsa:2048 -nodes -days 1 "
                                 "-subj /CN=127.0.0.1 -keyout '" + other_key + "' -out '" +
                                 other_cert + "' >> '" + Path("openssl.log") + "' 2>&1";
  ASSERT_EQ(std::system(make_other.c_str()), 0) << ReadAll(Path("openssl.log"));
  Client({"status", "--server", Address(), "--tls-ca", other_cert, "--token-file",
          Path("token"), "--deadline", "3"},
         1);
  // A --tls-ca that is not a PEM file is refused before any call, naming it.
  Client({"status", "--server", Address(), "--tls-ca", Path("token")}, 2);
  EXPECT_NE(ReadAll(Path("client.log")).find("--tls-ca=" + Path("token") + ": not a PEM file"),
            std::string::npos)
      << ReadAll(Path("client.log"));
  EXPECT_EQ(testing::RunCommand(CROSSCUT_WORKER_BIN,
                                {"--server", Address(), "--tls-ca", Path("token")},
                                Path("worker-bad.out"), Path("worker-bad.log")),
            2);
  EXPECT_NE(ReadAll(Path("worker-bad.log")).find("--tls-ca=" + Path("token") + ": not a PEM file"),
            std::string::npos)
      << ReadAll(Path("worker-bad.log"));
  EXPECT_EQ(Query("SELECT COUNT(*) FROM sweeps"), 1);
}

TEST_F(ServiceTest, AWorkerStoppedBySigtermReturnsItsLeaseAndExitsCleanly) {
  StartServer(0);
  // Four strokes: at 5 steps per stage a one-stroke smoke job is over in 5 s, before the
  // lease's progress is seen.
  const int64_t sweep =
      Submit(WriteSpec("one.yaml", "scenario: cutter\nscale: smoke\nbase: {cuts: 4}\n"));
  StartWorker("worker-stopped");
  ASSERT_TRUE(WaitFor(
      [&] {
        return Query("SELECT COUNT(*) FROM jobs WHERE state = 'leased' AND progress > 0.05") == 1;
      },
      120))
      << workers_[0]->Log();
  workers_[0]->Kill(SIGTERM);
  EXPECT_EQ(workers_[0]->Wait(30), 0) << workers_[0]->Log();
  // Back in the queue at once, and no attempt spent.
  EXPECT_EQ(Query("SELECT COUNT(*) FROM jobs WHERE state = 'queued' AND attempts = 0"), 1);
  EXPECT_NE(workers_[0]->Log().find("returned to the queue"), std::string::npos);
  StartWorker("worker-next");
  Client({"watch", std::to_string(sweep), "--server", Address(), "--quiet"});
  EXPECT_EQ(Query("SELECT attempts FROM jobs"), 1);
}

TEST_F(ServiceTest, AFailedJobIsReportedWithItsReasonAndWatchExitsNonZero) {
  StartServer(0, {"--max-particles-per-job", "50"});
  const int64_t sweep = Submit(WriteSpec("capped.yaml", "scenario: cutter\nscale: smoke\n"));
  StartWorker("worker-capped");
  Client({"watch", std::to_string(sweep), "--server", Address()}, 1);
  EXPECT_NE(ReadAll(Path("client.log")).find("max_particles=50"), std::string::npos)
      << ReadAll(Path("client.log"));
  EXPECT_EQ(Query("SELECT COUNT(*) FROM jobs WHERE state = 'failed' AND attempts = 1"), 1);
  EXPECT_EQ(Query("SELECT COUNT(*) FROM results"), 0);
}

TEST_F(ServiceTest, CancelStopsASweepAndWatchSaysSo) {
  StartServer(0);
  const std::string spec =
      WriteSpec("many.yaml", "scenario: cutter\nscale: smoke\nreplicates: 5\n");
  const int64_t sweep = Submit(spec);
  Client({"cancel", std::to_string(sweep), "--server", Address()});
  Client({"watch", std::to_string(sweep), "--server", Address(), "--quiet"}, 3);
  EXPECT_NE(
      ReadAll(Path("client.log"))
          .find("watch: sweep " + std::to_string(sweep) + " was cancelled: 0 done, 5 cancelled"),
      std::string::npos)
      << ReadAll(Path("client.log"));
  EXPECT_EQ(Query("SELECT COUNT(*) FROM jobs WHERE state = 'cancelled'"), 5);
  const std::string status = Client({"status", "--server", Address(), "--format", "csv"});
  EXPECT_NE(status.find("cutter sweep"), std::string::npos) << status;
}

}  // namespace
}  // namespace crosscut
