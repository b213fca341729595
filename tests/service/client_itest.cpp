// What the crosscut client says about a sweep, with real processes: watch's counts while
// workers lease jobs and once the sweep is cancelled, the tables of a sweep with no job
// done yet, and the files export writes.
#include <gtest/gtest.h>

#include <filesystem>
#include <set>

#include "tests/service/service_fixture.h"

namespace crosscut {
namespace {

using testing::Process;
using testing::ReadAll;
using testing::ServiceTest;
using testing::WaitFor;

bool Has(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

TEST_F(ServiceTest, WatchShowsTheLeasedJobsWhenWorkersTakeThemAndTheCountsOfACancelledSweep) {
  StartServer(0);
  const int64_t sweep =
      Submit(WriteSpec("four.yaml", "scenario: cutter\nscale: smoke\nreplicates: 4\n"));
  // Not a terminal: one line per change worth a line.
  Process watcher(CROSSCUT_CLI_BIN, {"watch", std::to_string(sweep), "--server", Address()},
                  Path("watch.log"));
  ASSERT_TRUE(WaitFor(
      [&] {
        return Has(watcher.Log(),
                   "0/4 done, 0 failed, 0 cancelled, "
                   "0 leased, 4 queued");
      },
      30))
      << watcher.Log();
  StartWorker("worker-two", 2);
  ASSERT_TRUE(
      WaitFor([&] { return Query("SELECT COUNT(*) FROM jobs WHERE state = 'leased'") == 2; }, 60))
      << workers_[0]->Log();
  // Each cutter job runs for seconds: the line comes while both are still leased.
  EXPECT_TRUE(WaitFor(
      [&] { return Has(watcher.Log(), "0/4 done, 0 failed, 0 cancelled, 2 leased, 2 queued"); },
      30))
      << watcher.Log();
  Client({"cancel", std::to_string(sweep), "--server", Address()});
  EXPECT_EQ(watcher.Wait(60), 3) << watcher.Log();
  const int64_t done = Query("SELECT COUNT(*) FROM jobs WHERE state = 'done'");
  EXPECT_EQ(Query("SELECT COUNT(*) FROM jobs WHERE state = 'cancelled'"), 4 - done);
  EXPECT_TRUE(Has(watcher.Log(), "/4 done, 0 failed, " + std::to_string(4 - done) +
                                     " cancelled, 0 leased, 0 queued"))
      << watcher.Log();
  EXPECT_TRUE(Has(watcher.Log(), "watch: sweep " + std::to_string(sweep) +
                                     " was cancelled: " + std::to_string(done) + " done, " +
                                     std::to_string(4 - done) + " cancelled"))
      << watcher.Log();
  // crosscut status says leased too, the DB's word.
  const std::string status = Client({"status", "--server", Address(), "--format", "csv"});
  EXPECT_TRUE(Has(status, ",leased,")) << status;
  EXPECT_FALSE(Has(status, "running")) << status;
}

TEST_F(ServiceTest, TheTablesOfASweepWithNoJobDoneSaySoAndExit1) {
  StartServer(0);
  const int64_t sweep =
      Submit(WriteSpec("two.yaml", "scenario: cutter\nscale: smoke\nreplicates: 2\n"));
  for (const char* kind : {"extraction", "bias", "delimitation"}) {
    for (const char* format : {"table", "csv"}) {
      std::filesystem::remove(Path("client.log"));
      const std::string out = Client(
          {"table", kind, std::to_string(sweep), "--server", Address(), "--format", format}, 1);
      EXPECT_EQ(out, "") << kind << " " << format;
      const std::string log = ReadAll(Path("client.log"));
      EXPECT_TRUE(Has(log, std::string("table ") + kind + ": 0 of 2 jobs done (2 queued); " +
                               "nothing to tabulate yet (crosscut watch " + std::to_string(sweep) +
                               ")"))
          << log;
    }
  }
  // Once nothing more can be done, there is nothing to wait for.
  Client({"cancel", std::to_string(sweep), "--server", Address()});
  std::filesystem::remove(Path("client.log"));
  Client({"table", "bias", std::to_string(sweep), "--server", Address()}, 1);
  EXPECT_TRUE(Has(ReadAll(Path("client.log")),
                  "table bias: 0 of 2 jobs done (2 cancelled); nothing to tabulate\n"))
      << ReadAll(Path("client.log"));
}

// A sweep with one job of two done: the first's twin was done by an earlier sweep, so
// it takes a copy of that result at submission, and no worker is left for the second.
TEST_F(ServiceTest, ATableOfASweepPartlyDoneSaysHowManyJobsItCoversAndExportNamesEveryFile) {
  StartServer(0);
  const int64_t first =
      Submit(WriteSpec("one.yaml",
                       "scenario: sphere_drop\ndesign: {factors: {drop_height_m: [0.001]}}\n"
                       "replicates: 1\n"));
  StartWorker("worker-once");
  Client({"watch", std::to_string(first), "--server", Address(), "--quiet"});
  workers_[0]->Kill(SIGTERM);
  ASSERT_EQ(workers_[0]->Wait(30), 0) << workers_[0]->Log();
  const int64_t sweep =
      Submit(WriteSpec("two.yaml",
                       "scenario: sphere_drop\ndesign: {factors: {drop_height_m: [0.001, 0.002]}}\n"
                       "replicates: 1\n"));
  ASSERT_EQ(Query("SELECT COUNT(*) FROM jobs WHERE state = 'done' AND sweep_id = " +
                  std::to_string(sweep)),
            1);
  std::filesystem::remove(Path("client.log"));
  const std::string table = Client(
      {"table", "observables", std::to_string(sweep), "--server", Address(), "--format", "csv"});
  EXPECT_EQ(Count(table, "\nsphere_drop,"), Count(table, "\n") - 1) << table;
  EXPECT_GE(Count(table, "\nsphere_drop,"), 1) << table;
  EXPECT_TRUE(Has(ReadAll(Path("client.log")),
                  "table observables: 1 of 2 jobs done (1 queued); the table covers those only"))
      << ReadAll(Path("client.log"));

  std::filesystem::remove(Path("client.log"));
  Client({"export", std::to_string(sweep), "--server", Address(), "--csv", Path("export")});
  const std::string log = ReadAll(Path("client.log"));
  int files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(Path("export"))) {
    ++files;
    EXPECT_TRUE(Has(log, " " + entry.path().filename().string()))
        << entry.path().filename() << " not named in: " << log;
  }
  EXPECT_EQ(files, 6);  // jobs, tallies, observables and the three tables
  EXPECT_EQ(Count(log, R"(\.csv)"), files) << log;
}

}  // namespace
}  // namespace crosscut
