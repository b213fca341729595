// The model against measurements through real processes: compare through a server and
// two worker processes (a second compare runs nothing; a worker killed with kill -9
// mid-compare changes no figure), compare of the paper's model with the paper's lab
// tests at smoke, and synth's files, which carry no trace of their truth.
#include <sqlite3.h>

#include "tests/service/service_fixture.h"

namespace crosscut::testing {
namespace {

const std::string kData = CROSSCUT_SOURCE_DIR "/data";

class LoopTest : public ServiceTest {
 protected:
  // The rows of a query as text, one line a row, columns joined by '|'; numbers with
  // every digit, NULL as "NULL".
  std::string Rows(const std::string& db_file, const std::string& sql) {
    sqlite3* db = nullptr;
    sqlite3_open_v2(db_file.c_str(), &db, SQLITE_OPEN_READONLY, nullptr);
    sqlite3_busy_timeout(db, 5000);
    sqlite3_stmt* stmt = nullptr;
    std::string out;
    if (sqlite3_prepare_v2(db, sql.c_str(), -1, &stmt, nullptr) == SQLITE_OK) {
      while (sqlite3_step(stmt) == SQLITE_ROW) {
        for (int c = 0; c < sqlite3_column_count(stmt); ++c) {
          if (c > 0) out += "|";
          if (sqlite3_column_type(stmt, c) == SQLITE_NULL) {
            out += "NULL";
          } else if (sqlite3_column_type(stmt, c) == SQLITE_FLOAT) {
            char text[40];
            std::snprintf(text, sizeof text, "%.17g", sqlite3_column_double(stmt, c));
            out += text;
          } else {
            out += reinterpret_cast<const char*>(sqlite3_column_text(stmt, c));
          }
        }
        out += "\n";
      }
    }
    sqlite3_finalize(stmt);
    sqlite3_close(db);
    return out;
  }
  std::string Figures(const std::string& db_file, int64_t comparison) {
    return Rows(db_file,
                "SELECT scenario, condition, observable, measured, sd, predicted, se, n, z FROM "
                "comparison_rows WHERE comparison_id = " +
                    std::to_string(comparison) + " ORDER BY row_index");
  }
};

TEST_F(LoopTest, CompareThroughAServerAndTwoWorkersSurvivesAKilledWorkerAndRunsNothingTheSecondTime) {
  StartServer(0, {"--lease-seconds", "2"});
  Client({"measurements", "import", kData + "/measurements/paper-cutter.csv", "--name",
          "paper-cutter", "--server", Address()});
  StartWorker("worker-doomed");
  StartWorker("worker-steady");
  Process compare(CROSSCUT_CLI_BIN,
                  {"--log-level", "warn", "compare", "--model", "paper", "--measurements",
                   "paper-cutter", "--server", Address(), "--quiet"},
                  Path("compare.log"));
  ASSERT_TRUE(WaitFor(
      [&] {
        return Query("SELECT COUNT(*) FROM jobs WHERE state = 'leased' AND progress > 0.1 AND "
                     "worker LIKE 'worker-doomed%'") == 1;
      },
      300))
      << workers_[0]->Log();
  workers_[0]->Kill(SIGKILL);
  ASSERT_EQ(compare.Wait(900), 0) << compare.Log();
  // 2 conditions (the baseline, aperture 15 mm) x 3 paired seeds; the killed worker's job
  // ran again, once.
  EXPECT_EQ(Query("SELECT COUNT(*) FROM jobs WHERE sweep_id = 1"), 6);
  EXPECT_EQ(Query("SELECT COUNT(*) FROM results r JOIN jobs j ON j.id = r.job_id WHERE j.sweep_id = 1"), 6);
  EXPECT_GE(Query("SELECT MAX(attempts) FROM jobs WHERE sweep_id = 1"), 2);
  const std::string first = Figures(Path("results.db"), 1);
  ASSERT_EQ(Count(first, "\n"), 8) << first;
  // The same model and set again: every job takes a copy of its twin's result; none is
  // leased.
  Client({"compare", "--model", "paper", "--measurements", "paper-cutter", "--server", Address(),
          "--quiet"});
  EXPECT_EQ(Query("SELECT COUNT(*) FROM jobs WHERE sweep_id = 2 AND attempts = 0 AND state = 'done'"), 6);
  EXPECT_EQ(Query("SELECT COUNT(*) FROM results r JOIN jobs j ON j.id = r.job_id "
                  "WHERE j.sweep_id = 2 AND r.worker LIKE 'reused: job %'"),
            6);
  EXPECT_EQ(Figures(Path("results.db"), 2), first);
  // An undisturbed run on a file of its own (embedded server and workers) gives the same
  // figures, digit for digit.
  Client({"measurements", "import", kData + "/measurements/paper-cutter.csv", "--name",
          "paper-cutter", "--db", Path("undisturbed.db")});
  Client({"compare", "--model", "paper", "--measurements", "paper-cutter", "--db",
          Path("undisturbed.db"), "--jobs", "2", "--quiet"});
  EXPECT_EQ(Figures(Path("undisturbed.db"), 1), first);
  // history lists both comparisons of the one version.
  const std::string history = Client({"history", "--server", Address(), "--format", "csv"});
  EXPECT_EQ(Count(history, ",paper,-,paper-cutter,smoke,"), 2) << history;
}

TEST_F(LoopTest, SynthWritesAMeasurementSetWithNoTraceOfItsTruth) {
  const std::string truth =
      "normal=hysteretic_linear(restitution=0.4137) tangential=coulomb_spring(mu_s=0.9) "
      "adhesion=adhesion_wall(f=0.2291) body=gravity";
  Client({"synth", "--truth", truth, "--conditions", kData + "/conditions/sphere-drop.csv",
          "--noise", "restitution=0.01", "--noise-default", "0.0005", "--seed", "7", "--db",
          Path("truth.db"), "--out", Path("set.csv"), "--quiet"});
  const std::string set = ReadAll(Path("set.csv"));
  ASSERT_EQ(Count(set, "\n"), 5) << set;
  EXPECT_EQ(Count(set, ",synthetic\n"), 4) << set;
  for (const char* trace : {"0.4137", "0.2291", "hysteretic", "coulomb", "adhesion", "gravity",
                            "truth", "model", "seed", "1000007"}) {
    EXPECT_EQ(set.find(trace), std::string::npos) << trace << " in\n" << set;
  }
  // It imports as any lab's set, and the comparison's file never saw the truth's runs.
  Client({"measurements", "import", Path("set.csv"), "--name", "blind", "--db",
          Path("model.db")});
  EXPECT_EQ(Rows(Path("model.db"), "SELECT COUNT(*) FROM sweeps"), "0\n");
  EXPECT_EQ(Rows(Path("model.db"), "SELECT COUNT(*) FROM measurements"), "4\n");
}

}  // namespace
}  // namespace crosscut::testing
