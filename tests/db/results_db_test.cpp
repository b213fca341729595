// The results database's state machine: leases, heartbeats, reports, expiry, cancel,
// and the dashboard views against hand-computed numbers. Time is injected.
#include "db/results_db.h"

#include "db/file_checks.h"
#include "db/migrations.h"

#include <gtest/gtest.h>
#include <sqlite3.h>

#include <cmath>
#include <filesystem>
#include <fstream>

namespace crosscut::db {
namespace {

class ResultsDbTest : public ::testing::Test {
 protected:
  void SetUp() override {
    path_ = std::filesystem::temp_directory_path() /
            ("crosscut_db_test_" + std::to_string(::getpid()) + "_" +
             ::testing::UnitTest::GetInstance()->current_test_info()->name() + ".db");
    std::filesystem::remove(path_);
    auto db = ResultsDb::Open(path_.string(), [this] { return now_; });
    ASSERT_TRUE(db.ok()) << db.status();
    db_ = std::move(*db);
  }
  void TearDown() override {
    db_.reset();
    for (const char* suffix : {"", "-wal", "-shm", ".lock"})
      std::filesystem::remove(path_.string() + suffix);
  }
  int64_t Sweep(int jobs) {
    NewSweep s{"test", "sphere_drop", "smoke", "scenario: sphere_drop", "abc", {}};
    for (int k = 0; k < jobs; ++k) {
      s.jobs.push_back(
          {"sphere_drop", "drop_height_m", std::to_string(k), double(k), 1, 1, "key", "spec"});
    }
    auto id = db_->CreateSweep(s);
    EXPECT_TRUE(id.ok()) << id.status();
    return *id;
  }
  int64_t Count(const std::string& sql) {
    sqlite3* raw = nullptr;
    sqlite3_open(path_.string().c_str(), &raw);
    sqlite3_stmt* stmt = nullptr;
    sqlite3_prepare_v2(raw, sql.c_str(), -1, &stmt, nullptr);
    int64_t n = -1;
    if (sqlite3_step(stmt) == SQLITE_ROW) n = sqlite3_column_int64(stmt, 0);
    sqlite3_finalize(stmt);
    sqlite3_close(raw);
    return n;
  }
  double Real(const std::string& sql) {
    sqlite3* raw = nullptr;
    sqlite3_open(path_.string().c_str(), &raw);
    sqlite3_stmt* stmt = nullptr;
    sqlite3_prepare_v2(raw, sql.c_str(), -1, &stmt, nullptr);
    double v = NAN;
    if (sqlite3_step(stmt) == SQLITE_ROW && sqlite3_column_type(stmt, 0) != SQLITE_NULL)
      v = sqlite3_column_double(stmt, 0);
    sqlite3_finalize(stmt);
    sqlite3_close(raw);
    return v;
  }
  // Result() with the cutter's delimitation: the coarse group delimited `coarse_delimited`
  // (1 g particles, ideal 0.1 kg), the fine group 60 particles of 5 g (ideal 0.3 kg).
  static ResultRow CutterResult(double sample_coarse, int64_t coarse_delimited) {
    ResultRow r = Result(3.0, 0.3, 1.0, sample_coarse);
    r.groups[0].delimitation =
        DelimitationRow{0.1, 1e-3 * coarse_delimited, coarse_delimited, 100, 20, 5,
                        coarse_delimited - 75};
    r.groups[1].delimitation = DelimitationRow{0.3, 0.3, 60, 64, 3, 2, 1};
    return r;
  }
  static ResultRow Result(double lot_fine, double sample_fine, double lot_coarse,
                          double sample_coarse) {
    ResultRow r;
    r.kernel_version = "test";
    r.groups = {{10.0, 1.0, lot_coarse, sample_coarse, 10, 5},
                {2.5, 4.0, lot_fine, sample_fine, 100, 50}};
    return r;
  }
  std::filesystem::path path_;
  double now_ = 1000.0;
  std::unique_ptr<ResultsDb> db_;
  LeasePolicy policy_{10.0, 2};
};

TEST_F(ResultsDbTest, MigratesToTheLatestSchemaAndReopensWithoutChange) {
  EXPECT_EQ(db_->schema_version(), static_cast<int>(Migrations().size()));
  Sweep(2);
  db_.reset();
  auto again = ResultsDb::Open(path_.string());
  ASSERT_TRUE(again.ok()) << again.status();
  EXPECT_EQ((*again)->schema_version(), static_cast<int>(Migrations().size()));
  EXPECT_EQ((*again)->GetSweep(1)->jobs, 2);
}

TEST_F(ResultsDbTest, LeasesTheOldestQueuedJobThenNothing) {
  const int64_t sweep = Sweep(2);
  auto first = db_->LeaseNext("w", policy_);
  auto second = db_->LeaseNext("w", policy_);
  auto third = db_->LeaseNext("w", policy_);
  ASSERT_TRUE(first.ok() && second.ok() && third.ok());
  EXPECT_EQ((*first)->job_id, 1);
  EXPECT_EQ((*second)->job_id, 2);
  EXPECT_FALSE(third->has_value());
  EXPECT_NE((*first)->token, (*second)->token);
  EXPECT_EQ(db_->GetSweep(sweep)->leased, 2);
}

TEST_F(ResultsDbTest, ARepeatedReportChangesNothing) {
  Sweep(1);
  auto lease = **db_->LeaseNext("w", policy_);
  EXPECT_EQ(*db_->ReportDone(lease.job_id, lease.token, Result(1, 0.1, 1, 0.1)),
            Outcome::kAccepted);
  EXPECT_EQ(*db_->ReportDone(lease.job_id, lease.token, Result(9, 9, 9, 9)),
            Outcome::kAlreadyReported);
  EXPECT_EQ(*db_->ReportFailed(lease.job_id, lease.token, "late"), Outcome::kAlreadyReported);
  EXPECT_EQ(Count("SELECT COUNT(*) FROM results"), 1);
  EXPECT_EQ(Count("SELECT COUNT(*) FROM tallies WHERE lot_mass_kg = 9"), 0);
  EXPECT_EQ(Count("SELECT COUNT(*) FROM jobs WHERE state = 'done'"), 1);
}

TEST_F(ResultsDbTest, AnExpiredLeaseIsRequeuedAndTheStaleAttemptsReportIgnored) {
  Sweep(1);
  auto stale = **db_->LeaseNext("slow", policy_);
  now_ += 5;  // a heartbeat within the lease renews it
  EXPECT_EQ(*db_->Heartbeat(stale.job_id, stale.token, 0.5, policy_), Outcome::kAccepted);
  now_ += 9;  // still within the renewed lease
  EXPECT_EQ(*db_->ExpireLeases(policy_), 0);
  now_ += 2;  // past it
  EXPECT_EQ(*db_->ExpireLeases(policy_), 1);
  EXPECT_EQ(Count("SELECT COUNT(*) FROM jobs WHERE state = 'queued'"), 1);
  auto fresh = **db_->LeaseNext("fast", policy_);
  EXPECT_EQ(fresh.job_id, stale.job_id);
  EXPECT_EQ(fresh.attempt, 2);
  EXPECT_EQ(*db_->Heartbeat(stale.job_id, stale.token, 0.9, policy_), Outcome::kStaleAttempt);
  EXPECT_EQ(*db_->ReportDone(stale.job_id, stale.token, Result(9, 9, 9, 9)),
            Outcome::kStaleAttempt);
  EXPECT_EQ(Count("SELECT COUNT(*) FROM results"), 0);
  EXPECT_EQ(*db_->ReportDone(fresh.job_id, fresh.token, Result(1, 0.1, 1, 0.1)),
            Outcome::kAccepted);
  EXPECT_EQ(Count("SELECT attempt FROM results"), 2);
  EXPECT_EQ(Count("SELECT COUNT(*) FROM tallies WHERE lot_mass_kg = 9"), 0);
}

TEST_F(ResultsDbTest, AJobWhoseLeasesKeepExpiringFailsWithTheReason) {
  const int64_t sweep = Sweep(1);
  for (int attempt = 1; attempt <= policy_.max_attempts; ++attempt) {
    auto lease = db_->LeaseNext("crashy", policy_);
    ASSERT_TRUE(lease.ok() && lease->has_value()) << attempt;
    now_ += policy_.lease_seconds + 1;
  }
  auto none = db_->LeaseNext("crashy", policy_);
  ASSERT_TRUE(none.ok());
  EXPECT_FALSE(none->has_value());
  auto summary = *db_->GetSweep(sweep);
  EXPECT_EQ(summary.failed, 1);
  ASSERT_EQ(summary.failures.size(), 1u);
  EXPECT_NE(summary.failures[0].find("lease expired 2 times"), std::string::npos)
      << summary.failures[0];
  EXPECT_TRUE(summary.finished());
}

TEST_F(ResultsDbTest, AReturnedLeaseIsQueuedAgainWithoutSpendingAnAttempt) {
  Sweep(1);
  auto lease = **db_->LeaseNext("leaving", policy_);
  EXPECT_EQ(*db_->ReturnLease(lease.job_id, lease.token), Outcome::kAccepted);
  auto again = **db_->LeaseNext("staying", policy_);
  EXPECT_EQ(again.attempt, 1);
  EXPECT_EQ(*db_->ReturnLease(lease.job_id, lease.token), Outcome::kStaleAttempt);
}

TEST_F(ResultsDbTest, CancelStopsQueuedAndRunningJobsAndRefusesTheirReports) {
  const int64_t sweep = Sweep(3);
  auto lease = **db_->LeaseNext("w", policy_);
  auto done = **db_->LeaseNext("w", policy_);
  ASSERT_EQ(*db_->ReportDone(done.job_id, done.token, Result(1, 0.1, 1, 0.1)), Outcome::kAccepted);
  ASSERT_TRUE(db_->CancelSweep(sweep).ok());
  EXPECT_EQ(*db_->Heartbeat(lease.job_id, lease.token, 0.5, policy_), Outcome::kCancelled);
  EXPECT_EQ(*db_->ReportDone(lease.job_id, lease.token, Result(1, 0.1, 1, 0.1)),
            Outcome::kCancelled);
  auto s = *db_->GetSweep(sweep);
  EXPECT_EQ(s.done, 1);
  EXPECT_EQ(s.cancelled_jobs, 2);
  EXPECT_TRUE(s.finished());
  EXPECT_EQ(db_->CancelSweep(99).code(), absl::StatusCode::kNotFound);
}

TEST_F(ResultsDbTest, ExtractionAndBiasViewsMatchPaperEquationOneByHand) {
  const int64_t sweep = Sweep(2);  // two replicates of one level, for mean and sd
  sqlite3* raw = nullptr;
  sqlite3_open(path_.string().c_str(), &raw);
  sqlite3_exec(raw, "UPDATE jobs SET level = '60', parameter = 'aperture_mm'", nullptr, nullptr,
               nullptr);
  sqlite3_close(raw);
  // Lot: 1 kg coarse (grade 1 g/t) and 3 kg fine (4 g/t). Replicate 1 samples 0.1 kg coarse
  // and 0.3 kg fine (a fair sample); replicate 2 samples 0.05 and 0.3 kg.
  auto a = **db_->LeaseNext("w", policy_);
  ASSERT_EQ(*db_->ReportDone(a.job_id, a.token, Result(3.0, 0.3, 1.0, 0.1)), Outcome::kAccepted);
  auto b = **db_->LeaseNext("w", policy_);
  ASSERT_EQ(*db_->ReportDone(b.job_id, b.token, Result(3.0, 0.3, 1.0, 0.05)), Outcome::kAccepted);
  auto rows = *db_->Extraction(sweep);
  ASSERT_EQ(rows.size(), 2u);
  // Coarse, replicate 2: sample share 0.05/0.35, lot share 1/4: Eq. 1 = 57.142857 %.
  const double coarse2 = 100.0 * (0.05 / 0.35) / 0.25;
  const double fine2 = 100.0 * (0.3 / 0.35) / 0.75;
  EXPECT_EQ(rows[0].diameter_mm, 10.0);
  EXPECT_NEAR(rows[0].mean_pct, (100.0 + coarse2) / 2, 1e-9);
  EXPECT_NEAR(rows[0].sd_pct, std::abs(100.0 - coarse2) / std::sqrt(2.0), 1e-9);
  EXPECT_EQ(rows[0].n, 2);
  EXPECT_NEAR(rows[1].mean_pct, (100.0 + fine2) / 2, 1e-9);
  auto bias = *db_->Bias(sweep);
  ASSERT_EQ(bias.size(), 1u);
  const double lot = (1.0 * 1 + 3.0 * 4) / 4.0;
  const double sample2 = (0.05 * 1 + 0.3 * 4) / 0.35;
  EXPECT_NEAR(bias[0].lot_grade_g_t, lot, 1e-12);
  EXPECT_NEAR(bias[0].bias_mean_pct, (0.0 + 100.0 * (sample2 / lot - 1.0)) / 2, 1e-9);
  EXPECT_EQ(bias[0].n, 2);
  // Result(): 10 coarse lot particles, 5 in the sample, per replicate; 100 and 50 fine.
  EXPECT_EQ(rows[0].lot_count, 20);
  EXPECT_EQ(rows[0].sample_count, 10);
  EXPECT_EQ(rows[1].lot_count, 200);
  // Two replicates: one degree of freedom, t = 12.706; half-width t sd / sqrt(2).
  const double sd = std::abs(100.0 - coarse2) / std::sqrt(2.0);
  const std::string where = " WHERE sweep_id = " + std::to_string(sweep) + " AND group_index = 0";
  EXPECT_NEAR(Real("SELECT ci95_half_pct FROM v_extraction" + where), 12.706 * sd / std::sqrt(2.0),
              1e-9);
  EXPECT_EQ(Count("SELECT COUNT(*) FROM v_extraction WHERE scale = 'smoke'"), 2);
  const double bias2 = 100.0 * (sample2 / lot - 1.0);  // replicate 1's bias is 0
  EXPECT_NEAR(Real("SELECT bias_ci95_half_pct FROM v_bias"),
              12.706 * (std::abs(bias2) / std::sqrt(2.0)) / std::sqrt(2.0), 1e-9);
}

TEST_F(ResultsDbTest, AVersionOneDatabaseKeepsItsResultsAndGainsEmptyDelimitationColumns) {
  db_.reset();
  std::filesystem::remove(path_);
  sqlite3* raw = nullptr;
  sqlite3_open(path_.string().c_str(), &raw);
  ASSERT_EQ(sqlite3_exec(raw, Migrations()[0].sql, nullptr, nullptr, nullptr), SQLITE_OK);
  const char* v1_rows = R"sql(
    PRAGMA user_version = 1;
    INSERT INTO sweeps(id, name, scenario, scale, spec_yaml, spec_hash)
      VALUES (1, 'old', 'cutter', 'smoke', 'scenario: cutter', 'abc');
    INSERT INTO jobs(id, sweep_id, ordinal, scenario, parameter, level, replicate, seed, job_key,
                     spec, state, updated_at)
      VALUES (1, 1, 0, 'cutter', 'aperture_mm', '60', 1, 1, 'key', x'00', 'done', 0);
    INSERT INTO results(job_id, attempt, kernel_version, spec_hash, job_key, seed, particles,
                        steps, time_step_s, simulated_time_s, wall_seconds, obstructed,
                        overflowed, held_mass_kg, mass_balance_ok, flowed, static_reached)
      VALUES (1, 1, 'old', 'abc', 'key', 1, 10, 10, 1e-5, 1, 1, 0, 0, 0, 1, 1, 1);
    INSERT INTO tallies VALUES (1, 0, 15, 60, 1.98, 1.0, 10, 0.1, 1);
  )sql";
  ASSERT_EQ(sqlite3_exec(raw, v1_rows, nullptr, nullptr, nullptr), SQLITE_OK)
      << sqlite3_errmsg(raw);
  sqlite3_close(raw);
  auto db = ResultsDb::Open(path_.string());
  ASSERT_TRUE(db.ok()) << db.status();
  EXPECT_EQ((*db)->schema_version(), static_cast<int>(Migrations().size()));
  auto jobs = (*db)->Jobs(1);
  ASSERT_TRUE(jobs.ok()) << jobs.status();
  ASSERT_EQ(jobs->size(), 1u);
  ASSERT_TRUE(jobs->front().result.has_value());
  ASSERT_EQ(jobs->front().result->groups.size(), 1u);
  EXPECT_EQ(jobs->front().result->groups[0].lot_mass_kg, 1.0);
  EXPECT_FALSE(jobs->front().result->groups[0].delimitation.has_value());
  EXPECT_EQ(Count("SELECT COUNT(*) FROM v_job_extraction"), 1);
  EXPECT_EQ(Count("SELECT COUNT(*) FROM v_delimitation"), 0);  // not recorded, not 0 %
}

TEST_F(ResultsDbTest, DelimitationViewsPoolTheReplicatesByHand) {
  Sweep(2);
  sqlite3* raw = nullptr;
  sqlite3_open(path_.string().c_str(), &raw);
  sqlite3_exec(raw, "UPDATE jobs SET level = '15', parameter = 'aperture_mm'", nullptr, nullptr,
               nullptr);
  sqlite3_close(raw);
  // Coarse (1 g particles, ideal 0.1 kg a run): replicate 1 delimits 80 and keeps 50 of
  // them (0.05 kg); replicate 2 delimits 75 and keeps none.
  auto a = **db_->LeaseNext("w", policy_);
  ASSERT_EQ(*db_->ReportDone(a.job_id, a.token, CutterResult(0.05, 80)), Outcome::kAccepted);
  auto b = **db_->LeaseNext("w", policy_);
  ASSERT_EQ(*db_->ReportDone(b.job_id, b.token, CutterResult(0.0, 75)), Outcome::kAccepted);
  // Read back whole.
  auto jobs = *db_->Jobs(1);
  ASSERT_TRUE(jobs[0].result && jobs[0].result->groups[0].delimitation);
  const DelimitationRow& d = *jobs[0].result->groups[0].delimitation;
  EXPECT_EQ(d.ideal_mass_kg, 0.1);
  EXPECT_EQ(d.delimited_count, 80);
  EXPECT_EQ(d.ballistic_count, 100);
  EXPECT_EQ(d.turned_away_at_edges_count, 20);
  EXPECT_EQ(d.turned_away_in_clear_count, 5);
  EXPECT_EQ(d.gained_count, 5);
  // Replicate 1: delimitation 80 g of the 100 g ideal, 80 %; retention 50 g of 80 g, 62.5 %.
  EXPECT_NEAR(Real("SELECT delimitation_pct FROM v_job_delimitation WHERE job_id = 1 AND "
                   "group_index = 0"),
              80.0, 1e-9);
  EXPECT_NEAR(Real("SELECT retention_pct FROM v_job_delimitation WHERE job_id = 1 AND "
                   "group_index = 0"),
              62.5, 1e-9);
  // Pooled over both: delimited 155 g of 200 g ideal, kept 50 g of 155 g.
  EXPECT_NEAR(Real("SELECT delimitation_pct FROM v_delimitation WHERE group_index = 0"),
              100.0 * 0.155 / 0.2, 1e-9);
  EXPECT_NEAR(Real("SELECT retention_pct FROM v_delimitation WHERE group_index = 0"),
              100.0 * 0.05 / 0.155, 1e-9);
  EXPECT_EQ(Count("SELECT ballistic_count FROM v_delimitation WHERE group_index = 0"), 200);
  EXPECT_EQ(Count("SELECT gained_count FROM v_delimitation WHERE group_index = 0"), 5);
  EXPECT_EQ(Count("SELECT n FROM v_delimitation WHERE group_index = 1"), 2);
  EXPECT_EQ(Count("SELECT COUNT(*) FROM v_delimitation WHERE scale = 'smoke'"), 2);
  EXPECT_NEAR(Real("SELECT retention_pct FROM v_delimitation WHERE group_index = 1"), 100.0,
              1e-9);
  // The accessor the server's GetDelimitation serves.
  auto pooled = db_->Delimitation(1);
  ASSERT_TRUE(pooled.ok()) << pooled.status();
  ASSERT_EQ(pooled->size(), 2u);
  EXPECT_EQ((*pooled)[0].parameter, "aperture_mm");
  EXPECT_EQ((*pooled)[0].level, "15");
  EXPECT_EQ((*pooled)[0].diameter_mm, 10.0);
  EXPECT_NEAR((*pooled)[0].delimitation_pct, 77.5, 1e-9);
  EXPECT_NEAR((*pooled)[0].retention_pct, 100.0 * 0.05 / 0.155, 1e-9);
  EXPECT_EQ((*pooled)[0].ballistic_count, 200);
  EXPECT_EQ((*pooled)[0].turned_away_at_edges_count, 40);
  EXPECT_EQ((*pooled)[0].turned_away_in_clear_count, 10);
  EXPECT_EQ((*pooled)[0].n, 2);
  EXPECT_EQ(db_->Delimitation(99).status().code(), absl::StatusCode::kNotFound);
}

TEST_F(ResultsDbTest, IdenticalJobsWaitForTheirTwinAndTakeACopyOfItsResult) {
  db_->set_reuse_kernel("test");
  const int64_t first = Sweep(2);  // both jobs have the key "key": the same job twice
  auto lease = **db_->LeaseNext("w", policy_);
  auto blocked = db_->LeaseNext("w", policy_);
  ASSERT_TRUE(blocked.ok());
  EXPECT_FALSE(blocked->has_value());  // its twin is running: it waits
  ASSERT_EQ(*db_->ReportDone(lease.job_id, lease.token, CutterResult(0.1, 80)),
            Outcome::kAccepted);
  EXPECT_EQ(db_->GetSweep(first)->done, 2);
  EXPECT_EQ(Count("SELECT COUNT(*) FROM tallies WHERE job_id = 2 AND delimited_count = 80 AND "
                  "ballistic_count = 100 AND gained_count = 5 AND ideal_mass_kg = 0.1"),
            1);
  EXPECT_EQ(Count("SELECT COUNT(*) FROM results WHERE attempt = 0 AND worker = 'reused: job 1'"), 1);
  EXPECT_EQ(Count("SELECT COUNT(*) FROM tallies WHERE job_id = 2 AND lot_mass_kg = 3.0"), 1);
  // A later sweep of the same job is done at submission; another kernel's is not.
  const int64_t second = Sweep(1);
  EXPECT_EQ(db_->GetSweep(second)->done, 1);
  db_->set_reuse_kernel("newer");
  const int64_t third = Sweep(1);
  EXPECT_EQ(db_->GetSweep(third)->queued, 1);
}

TEST_F(ResultsDbTest, ANewerSchemaIsRefusedRatherThanDamaged) {
  db_.reset();
  sqlite3* raw = nullptr;
  sqlite3_open(path_.string().c_str(), &raw);
  sqlite3_exec(raw, "PRAGMA user_version = 99", nullptr, nullptr, nullptr);
  sqlite3_close(raw);
  auto db = ResultsDb::Open(path_.string());
  EXPECT_EQ(db.status().code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_NE(db.status().message().find("99"), std::string::npos);
  EXPECT_NE(db.status().message().find(path_.string()), std::string::npos) << db.status();
  EXPECT_EQ(Count("PRAGMA user_version"), 99);
}

std::string FileText(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

TEST_F(ResultsDbTest, AFileThatIsNotSQLiteIsRefusedByNameAndLeftAsItWas) {
  db_.reset();
  TearDown();
  const std::string text = "diameter_mm,mass_kg\n15,0.3\n";  // a CSV given as --db
  std::ofstream(path_) << text;
  auto db = ResultsDb::Open(path_.string());
  EXPECT_EQ(db.status().code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_NE(db.status().message().find(path_.string() + " is not a SQLite database"),
            std::string::npos)
      << db.status();
  EXPECT_EQ(FileText(path_), text);
  EXPECT_FALSE(std::filesystem::exists(path_.string() + "-wal"));
}

TEST_F(ResultsDbTest, AnotherProgramsSQLiteDatabaseIsRefusedByNameAndLeftAsItWas) {
  db_.reset();
  TearDown();
  sqlite3* raw = nullptr;
  sqlite3_open(path_.string().c_str(), &raw);
  sqlite3_exec(raw, "CREATE TABLE customers (id INTEGER); INSERT INTO customers VALUES (7)",
               nullptr, nullptr, nullptr);
  sqlite3_close(raw);
  auto db = ResultsDb::Open(path_.string());
  EXPECT_EQ(db.status().code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_NE(db.status().message().find(path_.string() + " is a SQLite database but not crosscut's"),
            std::string::npos)
      << db.status();
  EXPECT_NE(db.status().message().find("tables: customers"), std::string::npos) << db.status();
  EXPECT_EQ(Count("SELECT COUNT(*) FROM sqlite_schema"), 1);
  EXPECT_EQ(Count("PRAGMA user_version"), 0);

  // One marked as another program's (its application_id) is refused by that mark.
  sqlite3_open(path_.string().c_str(), &raw);
  sqlite3_exec(raw, "PRAGMA application_id = 1234", nullptr, nullptr, nullptr);
  sqlite3_close(raw);
  db = ResultsDb::Open(path_.string());
  EXPECT_NE(db.status().message().find("another program's SQLite database (application_id=0x000004d2"),
            std::string::npos)
      << db.status();
}

TEST_F(ResultsDbTest, ANewDatabaseCarriesCrosscutsApplicationId) {
  EXPECT_EQ(Count("PRAGMA application_id"), 0x43524F53);
}

TEST_F(ResultsDbTest, ADamagedDatabaseFailsItsIntegrityCheckAndIsRefusedByName) {
  Sweep(400);  // several pages of jobs
  db_.reset();
  const int64_t pages = Count("PRAGMA page_count");
  ASSERT_GE(pages, 8);
  {
    // Scribble over a whole b-tree page in the middle of the file.
    std::fstream file(path_, std::ios::in | std::ios::out | std::ios::binary);
    file.seekp(4096 * (pages / 2));
    const std::string junk(4096, '\x5a');
    file.write(junk.data(), static_cast<std::streamsize>(junk.size()));
  }
  const std::string damaged = FileText(path_);
  auto db = ResultsDb::Open(path_.string());
  EXPECT_EQ(db.status().code(), absl::StatusCode::kDataLoss) << db.status();
  EXPECT_NE(db.status().message().find(path_.string() + " fails PRAGMA integrity_check"),
            std::string::npos)
      << db.status();
  EXPECT_NE(db.status().message().find("--backup"), std::string::npos) << db.status();
  EXPECT_EQ(FileText(path_), damaged);
}

TEST_F(ResultsDbTest, AtItsSizeCapAResultIsRefusedWholeAndTakenLaterWithTheSameLease) {
  const int64_t sweep = Sweep(60);
  std::vector<Lease> leases;
  for (int k = 0; k < 60; ++k) leases.push_back(**db_->LeaseNext("w", policy_));
  db_.reset();
  // A cap below the file's size holds it at its size: it can only fill what free room
  // its pages have.
  auto capped = ResultsDb::Open(path_.string(), [this] { return now_; }, OpenOptions{0.01});
  ASSERT_TRUE(capped.ok()) << capped.status();
  db_ = std::move(*capped);
  ResultRow big = Result(3.0, 0.3, 1.0, 0.1);
  for (int g = 0; g < 40; ++g) big.groups.push_back(big.groups[g % 2]);
  size_t refused = 0;
  absl::Status why;
  for (; refused < leases.size(); ++refused) {
    absl::StatusOr<Outcome> outcome = db_->ReportDone(leases[refused].job_id, leases[refused].token, big);
    if (!outcome.ok()) {
      why = outcome.status();
      break;
    }
    ASSERT_EQ(*outcome, Outcome::kAccepted);
  }
  ASSERT_LT(refused, leases.size()) << "the cap never filled";
  EXPECT_EQ(why.code(), absl::StatusCode::kResourceExhausted) << why;
  EXPECT_NE(why.message().find(path_.string() + " is full"), std::string::npos) << why;
  const int64_t refused_id = leases[refused].job_id;
  // Nothing of the refused report: its job still leased to the same attempt, no row of it.
  EXPECT_EQ(Count("SELECT COUNT(*) FROM results"), static_cast<int64_t>(refused));
  EXPECT_EQ(Count("SELECT COUNT(*) FROM tallies"), static_cast<int64_t>(refused * big.groups.size()));
  EXPECT_EQ(Count("SELECT COUNT(*) FROM results WHERE job_id = " + std::to_string(refused_id)), 0);
  EXPECT_EQ(Count("SELECT COUNT(*) FROM jobs WHERE state = 'leased' AND id = " +
                  std::to_string(refused_id)),
            1);
  // Space returns (no cap): the same attempt's report is taken, and the rest.
  db_.reset();
  db_ = std::move(*ResultsDb::Open(path_.string(), [this] { return now_; }));
  for (size_t k = refused; k < leases.size(); ++k) {
    EXPECT_EQ(*db_->ReportDone(leases[k].job_id, leases[k].token, big), Outcome::kAccepted);
  }
  EXPECT_EQ(db_->GetSweep(sweep)->done, 60);
  EXPECT_EQ(Count("SELECT COUNT(*) FROM jobs WHERE attempts = 1"), 60);
}

// A full disk refuses heartbeats as well as results: a lease's deadline then passes while
// its worker is alive and beating. No lease expires until a lease length (10 s here) after
// the last full write, so the worker renews it once there is room.
TEST_F(ResultsDbTest, NoLeaseExpiresUntilALeaseLengthAfterTheDatabaseWasLastFull) {
  Sweep(60);
  std::vector<Lease> leases;
  for (int k = 0; k < 60; ++k) leases.push_back(**db_->LeaseNext("w", policy_));  // due 1010
  db_.reset();
  db_ = std::move(*ResultsDb::Open(path_.string(), [this] { return now_; }, OpenOptions{0.01}));
  ResultRow big = Result(3.0, 0.3, 1.0, 0.1);
  for (int g = 0; g < 40; ++g) big.groups.push_back(big.groups[g % 2]);
  now_ = 1009.0;
  size_t reported = 0;
  while (reported < leases.size() &&
         db_->ReportDone(leases[reported].job_id, leases[reported].token, big).ok()) {
    ++reported;
  }
  ASSERT_LT(reported, leases.size()) << "the cap never filled";
  const int64_t leased = Count("SELECT COUNT(*) FROM jobs WHERE state = 'leased'");
  now_ = 1015.0;  // past every deadline, 6 s after the full write
  EXPECT_EQ(*db_->ExpireLeases(policy_), 0);
  EXPECT_EQ(Count("SELECT COUNT(*) FROM jobs WHERE state = 'leased'"), leased);
  now_ = 1019.5;  // 10.5 s after it: a lease not renewed meanwhile was not beating
  EXPECT_EQ(*db_->ExpireLeases(policy_), leased);
}

TEST_F(ResultsDbTest, ABackupIsAWholeCheckedCopyTakenWhileTheWriterHoldsTheDatabase) {
  const int64_t sweep = Sweep(5);
  const Lease lease = **db_->LeaseNext("w", policy_);
  ASSERT_EQ(*db_->ReportDone(lease.job_id, lease.token, Result(3.0, 0.3, 1.0, 0.1)),
            Outcome::kAccepted);
  const std::string copy = path_.string() + ".backup";
  absl::StatusOr<BackupReport> report = BackupDatabase(path_.string(), copy);
  ASSERT_TRUE(report.ok()) << report.status();
  EXPECT_GT(report->pages, 0);
  EXPECT_FALSE(std::filesystem::exists(copy + ".tmp"));
  auto from_copy = ResultsDb::Open(copy);
  ASSERT_TRUE(from_copy.ok()) << from_copy.status();
  EXPECT_EQ((*from_copy)->GetSweep(sweep)->jobs, 5);
  EXPECT_EQ((*from_copy)->GetSweep(sweep)->done, 1);
  from_copy->reset();
  for (const char* suffix : {"", "-wal", "-shm"}) std::filesystem::remove(copy + suffix);
  // A file that is not crosscut's is not copied.
  std::ofstream(path_.string() + ".txt") << "not a database";
  report = BackupDatabase(path_.string() + ".txt", copy);
  EXPECT_EQ(report.status().code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_FALSE(std::filesystem::exists(copy));
  EXPECT_FALSE(std::filesystem::exists(copy + ".tmp"));
  std::filesystem::remove(path_.string() + ".txt");
}

}  // namespace
}  // namespace crosscut::db
