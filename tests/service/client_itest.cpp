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
  ASSERT_TRUE(WaitFor([&] { return Has(watcher.Log(), "0/4 done, 0 failed, 0 cancelled, "
                                                      "0 leased, 4 queued"); },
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
  EXPECT_TRUE(Has(watcher.Log(), "watch: sweep " + std::to_string(sweep) + " was cancelled: " +
                                     std::to_string(done) + " done, " +
                                     std::to_string(4 - done) + " cancelled"))
      << watcher.Log();
  // crosscut status says leased too, the DB's word.
  const std::string status = Client({"status", "--server", Address(), "--format", "csv"});
  EXPECT_TRUE(Has(status, ",leased,")) << status;
  EXPECT_FALSE(Has(status, "running")) << status;
}

}  // namespace
}  // namespace crosscut
