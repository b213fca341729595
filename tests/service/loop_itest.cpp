// The model against measurements through real processes: compare through a server and
// two worker processes (a second compare runs nothing; a worker killed with kill -9
// mid-compare changes no figure), compare of the paper's model with the paper's lab
// tests at smoke, synth's files, which carry no trace of their truth, and diagnose,
// blind, through a server and two workers.
#include <sqlite3.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>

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
  // The rolls of data/conditions/spheres.csv synthesised (truth.db) from the bare model with
  // a constant rolling resistance mu_r, and imported as 'rolls' into blind.db beside the bare
  // model 'bare': what a fit then reads holds no trace of mu_r.
  void BlindRolls(const std::string& mu_r, const std::string& seed) {
    std::string rolls = "scenario,condition,observable,source\n";
    std::istringstream spheres(ReadAll(kData + "/conditions/spheres.csv"));
    for (std::string line; std::getline(spheres, line);)
      if (line.rfind("sphere_roll,", 0) == 0) rolls += line + "\n";
    { std::ofstream(Path("rolls.csv")) << rolls; }
    const std::string bare =
        "normal=hysteretic_linear(restitution=0.3) tangential=coulomb_spring(mu_s=0.6) "
        "body=gravity";
    Client({"synth", "--truth", bare + " rolling=rolling_constant(mu_r=" + mu_r + ")",
            "--conditions", Path("rolls.csv"), "--noise",
            "rolling_speed_m_s=0.005,roll_distance_m=0.01", "--seed", seed, "--db",
            Path("truth.db"), "--out", Path("set.csv"), "--quiet"});
    Client(
        {"measurements", "import", Path("set.csv"), "--name", "rolls", "--db", Path("blind.db")});
    Client({"model", "save", "bare", bare, "--db", Path("blind.db")});
  }
  std::string Figures(const std::string& db_file, int64_t comparison) {
    return Rows(db_file,
                "SELECT scenario, condition, observable, measured, sd, repeats, u, predicted, se, n, z FROM "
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
  // The truth's runs are in synth's file; the set imports as any lab's.
  EXPECT_EQ(Rows(Path("truth.db"), "SELECT COUNT(*) FROM jobs"), "6\n");
  Client({"measurements", "import", Path("set.csv"), "--name", "blind", "--db",
          Path("model.db")});
  EXPECT_EQ(Rows(Path("model.db"), "SELECT COUNT(*) FROM measurements"), "4\n");
}

// A value of the JSON text after `key` (a number), NaN when absent.
double JsonValueAfter(const std::string& json, const std::string& key) {
  const size_t at = json.find(key);
  return at == std::string::npos ? std::nan("") : std::strtod(json.c_str() + at + key.size(), nullptr);
}

// diagnose through a server and two worker processes, blind: the truth (a bare model with
// air drag) lives only in synth's own file. The drops' signatures are run once: a second
// diagnosis at the same conditions (a decoy set measured on the bare model) takes every
// signature run from the first and runs only its best fits.
TEST_F(LoopTest, DiagnoseThroughAServerAndTwoWorkersNamesAHiddenDragAndReusesItsSignatures) {
  const std::string bare =
      "normal=hysteretic_linear(restitution=0.3) tangential=coulomb_spring(mu_s=0.6) body=gravity";
  const std::string drops = kData + "/conditions/drops.csv";
  for (const auto& [truth, seed, out] :
       {std::tuple{bare + " body=air_drag(air_density=4.3)", "3", "dragged.csv"},
        std::tuple{bare, "4", "decoy.csv"}}) {
    Client({"synth", "--truth", truth, "--conditions", drops, "--noise",
            "impact_speed_m_s=0.01,rebound_ratio=0.002", "--seed", seed, "--db", Path("truth.db"),
            "--out", Path(out), "--quiet"});
  }
  StartServer(0, {});
  StartWorker("worker-a");
  StartWorker("worker-b");
  for (const char* set : {"dragged", "decoy"}) {
    Client({"measurements", "import", Path(std::string(set) + ".csv"), "--name", set, "--server",
            Address()});
  }
  Client({"model", "save", "bare", bare, "--server", Address()});
  const std::string named = Client({"diagnose", "--model", "bare", "--measurements", "dragged",
                                    "--replicates", "1", "--server", Address(), "--format",
                                    "json", "--quiet"});
  EXPECT_NE(named.find("\"verdict\": \"effect\""), std::string::npos) << named;
  EXPECT_NE(named.find("\"candidates\": [\n    {\"effect\": \"air_drag\""), std::string::npos)
      << named;
  const double density = JsonValueAfter(named, "\"air_drag.air_density\": {\"value\": ");
  EXPECT_NEAR(density, 4.3, 0.25 * 4.3) << named;
  EXPECT_LE(JsonValueAfter(named, "\"chi2_per_dof_after\": "), 2.0) << named;
  // Sweep 1 ran the signatures (7 candidates' design models at 5 conditions), sweep 2
  // the best fits.
  const int64_t signature_jobs = Query("SELECT COUNT(*) FROM jobs WHERE sweep_id = 1");
  EXPECT_EQ(signature_jobs, 190);
  const std::string decoy = Client({"diagnose", "--model", "bare", "--measurements", "decoy",
                                    "--replicates", "1", "--server", Address(), "--format",
                                    "json", "--quiet"});
  EXPECT_NE(decoy.find("\"verdict\": \"none_needed\""), std::string::npos) << decoy;
  EXPECT_EQ(Query("SELECT COUNT(*) FROM jobs WHERE sweep_id = 3"), signature_jobs);
  EXPECT_EQ(Query("SELECT COUNT(*) FROM results r JOIN jobs j ON j.id = r.job_id "
                  "WHERE j.sweep_id = 3 AND r.worker LIKE 'reused: job %'"),
            signature_jobs);
  // fit, through the same server: the drag added and refined by runs, saved as a version
  // of its own (parent bare), compared; history shows the error fall.
  const std::string fitted = Client({"fit", "--model", "bare", "--add", "air_drag",
                                     "--measurements", "dragged", "--save", "bare-drag",
                                     "--replicates", "1", "--server", Address(), "--format",
                                     "json", "--quiet"});
  EXPECT_LE(JsonValueAfter(fitted, "\"chi2_per_dof\": "), 2.0) << fitted;
  const std::string history = Client({"history", "--server", Address(), "--format", "csv"});
  EXPECT_EQ(Count(history, ",bare-drag,bare,dragged,smoke,"), 1) << history;
  const std::string version = Client({"model", "show", "bare-drag", "--server", Address(),
                                      "--format", "json"});
  const double fitted_density = JsonValueAfter(version, "air_drag(air_density=");
  EXPECT_NEAR(fitted_density, 4.3, 0.25 * 4.3) << version;
  // Nothing of the truth reached the server (a fitted density is not the truth's 4.3).
  EXPECT_EQ(Query("SELECT COUNT(*) FROM sweeps WHERE spec_yaml LIKE '%air_density=4.3)%' OR "
                  "spec_yaml LIKE '%air_density=4.3,%'"),
            0);
}

// The drops and two spinning drops, on a restitution of 0.2882 against the model's 0.3:
// the spin responds to the restitution in an S that its quadratic surrogate misses, so the
// surrogate ranks restitution below the three it verifies, and those leave the verdict
// `unexplained`. It is not said before every candidate has been run at its best point:
// then restitution is named (docs/diagnose.md, "Verified by runs").
TEST_F(LoopTest, DiagnoseRunsEveryCandidateBeforeItSaysUnexplained) {
  const std::string bare =
      "normal=hysteretic_linear(restitution=0.3) tangential=coulomb_spring(mu_s=0.6) body=gravity";
  std::string conditions = ReadAll(kData + "/conditions/drops.csv");
  conditions +=
      "sphere_drop,diameter_mm=10 drop_height_m=0.02 spin_rad_s=50,rebound_spin_rad_s,spinning\n"
      "sphere_drop,diameter_mm=10 drop_height_m=0.02 spin_rad_s=100,rebound_spin_rad_s,faster\n";
  { std::ofstream(Path("conditions.csv")) << conditions; }
  Client({"synth", "--truth",
          "normal=hysteretic_linear(restitution=0.2882) tangential=coulomb_spring(mu_s=0.6) "
          "body=gravity",
          "--conditions", Path("conditions.csv"), "--noise",
          "impact_speed_m_s=0.01,rebound_ratio=0.002,rebound_spin_rad_s=0.2", "--seed", "1", "--db",
          Path("truth.db"), "--out", Path("set.csv"), "--quiet"});
  Client({"measurements", "import", Path("set.csv"), "--name", "set", "--db", Path("blind.db")});
  Client({"model", "save", "bare", bare, "--db", Path("blind.db")});
  const std::string named =
      Client({"diagnose", "--model", "bare", "--measurements", "set", "--replicates", "1", "--db",
              Path("blind.db"), "--format", "json", "--quiet"});
  EXPECT_NE(named.find("\"verdict\": \"effect\""), std::string::npos) << named;
  EXPECT_NE(named.find("\"candidates\": [\n    {\"effect\": \"hysteretic_linear.restitution\""),
            std::string::npos)
      << named;
  // Every candidate was run: none is left with the surrogate's figures.
  EXPECT_EQ(named.find("\"verified\": false"), std::string::npos) << named;
  const double e = JsonValueAfter(named, "\"hysteretic_linear.restitution\": {\"value\": ");
  EXPECT_NEAR(e, 0.2882, 0.01) << named;
}

// A constant rolling resistance past mu_r of about 0.45 keeps the launched sphere from
// rolling at all: every roll is the same slide, and chi^2 is flat over the rest of the
// span. fit started there (mu_r 0.8) found 1401 at all three points and stopped where it
// began; it now widens the bracket on a plateau and comes down towards the truth (0.4325).
TEST_F(LoopTest, FitStartedOnAPlateauWidensItsBracketAndLeavesIt) {
  BlindRolls("0.4325", "1");
  const std::string fitted =
      Client({"fit", "--model", "bare", "--add", "rolling_constant(mu_r=0.8)", "--measurements",
              "rolls", "--save", "rolling", "--replicates", "1", "--db", Path("blind.db"),
              "--format", "json", "--quiet"});
  // On the plateau chi^2/dof is 1401 / 6 = 233.
  EXPECT_LT(JsonValueAfter(fitted, "\"chi2_per_dof\": "), 100.0) << fitted;
  const std::string version =
      Client({"model", "show", "rolling", "--db", Path("blind.db"), "--format", "json"});
  const double mu_r = JsonValueAfter(version, "rolling_constant(mu_r=");
  EXPECT_LT(mu_r, 0.5) << version;
  EXPECT_GT(mu_r, 0.3) << version;
}

// "fit: round 2: mu_r = 0.1 0.2 0.3 give chi^2 4 3 5" -> {0.1, 0.2, 0.3, 4, 3, 5}.
std::vector<double> RoundFigures(const std::string& line) {
  std::vector<double> out;
  std::istringstream words(line.substr(line.find(" = ") + 3));
  for (std::string word; words >> word;) {
    if (word == "give" || word == "chi^2") continue;
    out.push_back(std::stod(word));
  }
  return out;
}

TEST_F(LoopTest, FitRunsTheLastRoundsVertexAndKeepsTheBestPointItRan) {
  BlindRolls("0.17", "2");
  Client({"fit", "--model", "bare", "--add", "rolling_constant", "--measurements", "rolls",
          "--save", "rolling", "--replicates", "1", "--db", Path("blind.db")});
  const std::string log = ReadAll(Path("client.log"));
  std::vector<double> last_round, all_x, all_chi2;
  std::string vertex_line;
  std::istringstream lines(log);
  for (std::string line; std::getline(lines, line);) {
    if (line.rfind("fit: round ", 0) == 0) {
      last_round = RoundFigures(line);
      ASSERT_EQ(last_round.size(), 6u) << line;
      for (int k = 0; k < 3; ++k)
        all_x.push_back(last_round[k]), all_chi2.push_back(last_round[k + 3]);
    }
    if (line.rfind("fit: the last vertex: ", 0) == 0) vertex_line = line;
  }
  ASSERT_FALSE(last_round.empty()) << log;
  ASSERT_FALSE(vertex_line.empty()) << log;
  const double vertex = std::stod(vertex_line.substr(vertex_line.find(" = ") + 3));
  const double vertex_chi2 = std::stod(vertex_line.substr(vertex_line.find("chi^2 ") + 6));
  // The last run is the parabola's vertex, not a point of the last round run again.
  for (int k = 0; k < 3; ++k) EXPECT_NE(vertex, last_round[k]) << log;
  all_x.push_back(vertex);
  all_chi2.push_back(vertex_chi2);
  const size_t best = std::min_element(all_chi2.begin(), all_chi2.end()) - all_chi2.begin();
  const std::string version =
      Client({"model", "show", "rolling", "--db", Path("blind.db"), "--format", "json"});
  // Both figures as the log prints them: four significant digits.
  EXPECT_NEAR(JsonValueAfter(version, "rolling_constant(mu_r="), all_x[best], 1e-3 * all_x[best])
      << log << version;
}

// docs/lab-tests.md's smoke rows with the paper's Solution 2: the angle of seed 1 and the
// mean +- SE of seeds 1 to 3.
struct PageAngle {
  std::string scenario, observable;
  double seed1 = 0, mean = 0, se = 0;
};

std::vector<PageAngle> LabTestsPageAngles() {
  const std::map<std::string, std::pair<std::string, std::string>> names = {
      {"lifting cylinder|repose", {"lifting_cylinder", "repose_angle_deg"}},
      {"shear box|internal friction", {"shear_box", "internal_friction_angle_deg"}},
      {"draw-down|upper slopes", {"draw_down", "internal_friction_angle_deg"}},
      {"draw-down|lower heap", {"draw_down", "repose_angle_deg"}}};
  const std::regex row(
      R"(^\| ([a-z -]+), smoke \| ([a-z ]+) \| ([0-9.]+),[^|]*\| ([0-9.]+) \+- ([0-9.]+) \|.*)");
  std::vector<PageAngle> out;
  std::istringstream lines(ReadAll(CROSSCUT_SOURCE_DIR "/docs/lab-tests.md"));
  for (std::string line; std::getline(lines, line);) {
    std::smatch m;
    if (!std::regex_match(line, m, row)) continue;
    const auto name = names.find(m[1].str() + "|" + m[2].str());
    if (name == names.end()) continue;
    out.push_back({name->second.first, name->second.second, std::stod(m[3]), std::stod(m[4]),
                   std::stod(m[5])});
  }
  return out;
}

TEST_F(LoopTest, ThePapersModelOnThePapersLabTestsAtSmokeGivesTheAnglesOfTheLabTestsPage) {
  const std::vector<PageAngle> page = LabTestsPageAngles();
  ASSERT_EQ(page.size(), 4u) << "docs/lab-tests.md lost its smoke rows";
  Client({"measurements", "import", kData + "/measurements/paper-lab.csv", "--name", "paper-lab",
          "--db", Path("lab.db")});
  Client({"compare", "--model", "paper", "--measurements", "paper-lab", "--db", Path("lab.db"),
          "--jobs", "2", "--quiet"});
  for (const PageAngle& a : page) {
    SCOPED_TRACE(a.scenario + "." + a.observable);
    const std::string where = " WHERE scenario = '" + a.scenario + "' AND observable = '" +
                              a.observable + "'";
    const double predicted = std::stod(Rows(Path("lab.db"), "SELECT predicted FROM comparison_rows" + where));
    const double se = std::stod(Rows(Path("lab.db"), "SELECT se FROM comparison_rows" + where));
    // The page's seed 1 (crosscut sim) is the comparison's seed 1, run through the service.
    const double seed1 = std::stod(Rows(
        Path("lab.db"), "SELECT o.value FROM observables o JOIN jobs j ON j.id = o.job_id WHERE "
                        "j.seed = 1 AND j.scenario = '" + a.scenario + "' AND o.name = '" +
                            a.observable + "'"));
    EXPECT_NEAR(seed1, a.seed1, 0.05);
    // The mean over seeds 1 to 3 is the page's, to its last digit (its SE is the scale
    // by which "reproduced" is judged; the figures are deterministic).
    EXPECT_NEAR(predicted, a.mean, 0.05);
    EXPECT_LT(std::abs(predicted - a.mean), se);
    EXPECT_NEAR(se, a.se, 0.006);  // the page rounds to 0.01
  }
}

}  // namespace
}  // namespace crosscut::testing
