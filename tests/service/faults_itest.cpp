// The service against a full disk and a damaged or foreign database, with real processes:
// results refused at the database's size cap are kept by the workers until there is room,
// a backup taken while serving is whole, and a server refuses a file it cannot trust.
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>

#include "absl/strings/str_format.h"
#include "tests/service/service_fixture.h"

namespace crosscut {
namespace {

using testing::Process;
using testing::ReadAll;
using testing::RunCommand;
using testing::ServiceTest;
using testing::WaitFor;

void StopAndWait(Process& process) {
  process.Kill(SIGTERM);
  ASSERT_EQ(process.Wait(30), 0) << process.Log();
}

// --max-db-mib is a size-capped disk for the database alone: the same SQLITE_FULL.
TEST_F(ServiceTest, AtItsSizeCapTheServerRefusesResultsAndTheWorkerKeepsThemUntilThereIsRoom) {
  const std::vector<std::string> lease = {"--lease-seconds", "4"};
  StartServer(0, lease);
  const int port = port_;
  const int64_t sweep = Submit(WriteSpec("drops.yaml", "scenario: sphere_drop\nreplicates: 60\n"));
  StopAndWait(*server_);
  // The cap: the file as it is now and a few pages of room.
  const double mib = (Query("PRAGMA page_count") + 4) * Query("PRAGMA page_size") / 1048576.0;
  std::vector<std::string> capped = lease;
  capped.insert(capped.end(), {"--max-db-mib", absl::StrFormat("%.6f", mib)});
  StartServer(port, capped);
  StartWorker("worker-patient");
  ASSERT_TRUE(
      WaitFor([&] { return server_->Log().find("result not stored") != std::string::npos; }, 120))
      << server_->Log();
  const int64_t stored = Query("SELECT COUNT(*) FROM results");
  EXPECT_LT(stored, 60);
  EXPECT_NE(server_->Log().find("is full"), std::string::npos) << server_->Log();
  // Over two leases' length later the waiting result's lease still holds: the worker's
  // heartbeat goes on while it retries.
  std::this_thread::sleep_for(std::chrono::seconds(9));
  EXPECT_EQ(Query("SELECT COUNT(*) FROM results"), stored);
  EXPECT_EQ(Query("SELECT COUNT(*) FROM jobs WHERE state = 'leased'"), 1);
  EXPECT_EQ(Query("SELECT MAX(attempts) FROM jobs"), 1);
  // Room again: the server restarts without the cap, and the waiting report is taken.
  StopAndWait(*server_);
  StartServer(port, lease);
  Client({"watch", std::to_string(sweep), "--server", Address(), "--quiet"});
  EXPECT_EQ(Query("SELECT COUNT(*) FROM results"), 60);
  EXPECT_EQ(Query("SELECT COUNT(*) FROM jobs WHERE state = 'done' AND attempts = 1"), 60);
  EXPECT_EQ(DoneLines(60), 60);  // each ran once: no result was lost and run again
  EXPECT_NE(workers_[0]->Log().find("not taken yet"), std::string::npos) << workers_[0]->Log();
}

// A real full disk: the database on a small tmpfs, filled by a ballast file while a job
// runs, then given room again by deleting the ballast, with no restart. Mounting needs
// root; without it the test is skipped and says so.
TEST_F(ServiceTest, OnARealFullDiskAResultWaitsAndIsTakenWhenSpaceReturnsWithoutARestart) {
  const std::string disk = Path("disk");
  std::filesystem::create_directories(disk);
  if (std::system(("mount -t tmpfs -o size=8m tmpfs '" + disk + "' 2>/dev/null").c_str()) != 0) {
    GTEST_SKIP() << "mount -t tmpfs needs root; the --max-db-mib test covers the same path";
  }
  struct Unmount {
    std::string at;
    ~Unmount() { std::system(("umount -l '" + at + "'").c_str()); }
  } unmount{disk};
  db_file_ = "disk/results.db";
  StartServer(0, {"--lease-seconds", "2"});
  const int64_t sweep = Submit(WriteSpec("cutter.yaml",
                                         "scenario: cutter\nscale: smoke\nreplicates: 3\n"
                                         "base: {feed_t_h: 40, simulated_width_m: 0.1}\n"));
  StartWorker("worker-patient");
  ASSERT_TRUE(WaitFor(
      [&] {
        return Query("SELECT COUNT(*) FROM jobs WHERE state = 'leased' AND progress > 0.2") == 1;
      },
      120))
      << workers_[0]->Log();
  // Every byte the disk has left goes to the ballast.
  std::system(("dd if=/dev/zero of='" + disk + "/ballast' bs=64k 2>/dev/null").c_str());
  ASSERT_TRUE(
      WaitFor([&] { return server_->Log().find("result not stored") != std::string::npos; }, 60))
      << server_->Log();
  EXPECT_NE(server_->Log().find("is full"), std::string::npos) << server_->Log();
  const int64_t stored = Query("SELECT COUNT(*) FROM results");
  // Over two lease lengths later the lease stands. (Here the heartbeats still fit in the
  // pages the WAL file already has; when they do not, no lease expires until a lease
  // length after the last full write: ResultsDbTest.NoLeaseExpiresUntil...)
  std::this_thread::sleep_for(std::chrono::seconds(5));
  EXPECT_EQ(Query("SELECT COUNT(*) FROM results"), stored);
  EXPECT_EQ(Query("SELECT COUNT(*) FROM jobs WHERE state = 'leased'"), 1);
  std::filesystem::remove(disk + "/ballast");
  Client({"watch", std::to_string(sweep), "--server", Address(), "--quiet"});
  EXPECT_EQ(Query("SELECT COUNT(*) FROM results"), 3);
  EXPECT_EQ(Query("SELECT COUNT(*) FROM jobs WHERE state = 'done' AND attempts = 1"), 3);
  EXPECT_EQ(DoneLines(3), 3);
  workers_.clear();
  server_.reset();
}

// A server started on `db`: its exit code and log (it is expected to refuse).
std::pair<int, std::string> StartRefused(const std::string& db, const std::string& log) {
  Process server(CROSSCUT_SERVER_BIN, {"--listen", "127.0.0.1:0", "--db", db}, log);
  const int code = server.Wait(30);
  return {code, server.Log()};
}

TEST_F(ServiceTest, ABackupTakenWhileServingIsWholeAndTheServerRefusesADamagedOrForeignDb) {
  StartServer(0);
  const int64_t sweep =
      Submit(WriteSpec("drops.yaml",
                       "scenario: sphere_drop\nreplicates: 100\n"
                       "design: {factors: {drop_height_m: [0.01, 0.02, 0.03]}}\n"));
  StartWorker("worker-busy");
  ASSERT_TRUE(WaitFor([&] { return Query("SELECT COUNT(*) FROM results") >= 20; }, 120));
  // While the worker reports.
  const int code =
      RunCommand(CROSSCUT_SERVER_BIN, {"--db", Path("results.db"), "--backup", Path("copy.db")},
                 Path("backup.out"), Path("backup.log"));
  ASSERT_EQ(code, 0) << ReadAll(Path("backup.log"));
  EXPECT_NE(ReadAll(Path("backup.out")).find("integrity_check ok"), std::string::npos)
      << ReadAll(Path("backup.out"));
  Client({"watch", std::to_string(sweep), "--server", Address(), "--quiet"});
  StopAndWait(*workers_[0]);
  StopAndWait(*server_);
  // The copy is one moment's database: every job it has done has its one result and
  // observables, and no other job has any.
  const int64_t copied_done = Query("SELECT COUNT(*) FROM jobs WHERE state = 'done'", "copy.db");
  EXPECT_EQ(Query("SELECT COUNT(*) FROM jobs", "copy.db"), 300);
  EXPECT_GE(copied_done, 20);
  EXPECT_EQ(Query("SELECT COUNT(*) FROM results", "copy.db"), copied_done);
  EXPECT_EQ(Query("SELECT COUNT(*) FROM results r JOIN jobs j ON j.id = r.job_id "
                  "WHERE j.state = 'done'",
                  "copy.db"),
            copied_done);
  EXPECT_EQ(Query("SELECT COUNT(DISTINCT job_id) FROM observables", "copy.db"), copied_done);

  // The served file, damaged: a page in its middle overwritten.
  const int64_t pages = Query("PRAGMA page_count");
  {
    std::fstream file(Path("results.db"), std::ios::in | std::ios::out | std::ios::binary);
    file.seekp(Query("PRAGMA page_size") * (pages / 2));
    const std::string junk(4096, '\x5a');
    file.write(junk.data(), static_cast<std::streamsize>(junk.size()));
  }
  auto [damaged_code, damaged_log] = StartRefused(Path("results.db"), Path("damaged.log"));
  EXPECT_EQ(damaged_code, 1) << damaged_log;
  EXPECT_NE(damaged_log.find(Path("results.db") + " fails PRAGMA integrity_check"),
            std::string::npos)
      << damaged_log;
  // A file that is not a database, given as --db by mistake, is named and left alone.
  std::ofstream(Path("notes.csv")) << "scenario,observable,value\n";
  auto [foreign_code, foreign_log] = StartRefused(Path("notes.csv"), Path("foreign.log"));
  EXPECT_EQ(foreign_code, 1) << foreign_log;
  EXPECT_NE(foreign_log.find(Path("notes.csv") + " is not a SQLite database"), std::string::npos)
      << foreign_log;
  EXPECT_EQ(ReadAll(Path("notes.csv")), "scenario,observable,value\n");

  // The backup serves in the damaged file's place, and its sweep can be finished.
  std::filesystem::rename(Path("results.db"), Path("damaged.db"));
  std::filesystem::rename(Path("copy.db"), Path("results.db"));
  StartServer(0);
  StartWorker("worker-after");
  Client({"watch", std::to_string(sweep), "--server", Address(), "--quiet"});
  EXPECT_EQ(Query("SELECT COUNT(*) FROM results"), 300);
}

}  // namespace
}  // namespace crosscut
