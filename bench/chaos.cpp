// Randomized fault injection on the sweep service, with real processes on 127.0.0.1.
// Each trial starts crosscut-server on a fresh database and three crosscut-workers,
// submits a sweep of short smoke cutter jobs, and, at seeded random times until the sweep
// has finished, kills a worker or the server with SIGKILL (a new worker, or the server
// again on the same database and port, takes its place) or stops a worker with SIGSTOP
// for longer than its lease and resumes it: a zombie that heartbeats and reports late.
// Then it checks that every job was done exactly once with the undisturbed run's result,
// that `crosscut watch` exited 0, and that the tables equal the undisturbed run's byte for
// byte. docs/reliability.md has the figures.
//
// Run: build/bench/crosscut_chaos --trials 100 --seed 1 [--format json]
#include <sqlite3.h>

#include <chrono>
#include <filesystem>
#include <iostream>
#include <map>
#include <optional>
#include <random>
#include <regex>

#include "CLI/CLI.hpp"
#include "absl/strings/str_format.h"
#include "spdlog/sinks/stdout_color_sinks.h"
#include "spdlog/spdlog.h"
#include "tests/service/process.h"

namespace {

using crosscut::testing::Process;
using crosscut::testing::ReadAll;
using crosscut::testing::RunCommand;
using crosscut::testing::WaitFor;
namespace fs = std::filesystem;

// Twelve jobs of 1 to 2 s each on one core: long enough to be killed mid-run, short
// enough for a hundred trials in half an hour.
constexpr char kSweep[] =
    "name: chaos\nscenario: cutter\nscale: smoke\nreplicates: 4\n"
    "base: {feed_t_h: 40, simulated_width_m: 0.1}\n"
    "design: {factors: {aperture_mm: [45, 60, 75]}}\n";
constexpr int kJobs = 12;

// The binaries under test: the build's, or copies (--bin-dir) so that a rebuild during a
// long run does not change them.
std::string g_server_bin = CROSSCUT_SERVER_BIN, g_worker_bin = CROSSCUT_WORKER_BIN,
            g_cli_bin = CROSSCUT_CLI_BIN;
constexpr double kLeaseSeconds = 2.0;
// Faults come every 1 to 4 s, far more often than on a real cluster, so one job may lose
// several leases; the server's cap on attempts (3 by default, against a job that kills its
// worker) would fail it. It is raised here: the trials test that no job is lost by the
// service, not the cap.
constexpr int kMaxAttempts = 50;
constexpr int kWorkers = 3;

// The rows of `sql` on the database at `path`, each as one string of its columns (reals
// with 17 digits, so a difference in the last bit shows), keyed by the first column;
// columns named job_id are left out (ids are the database's, not the job's).
std::multimap<int64_t, std::string> Rows(const std::string& path, const std::string& sql) {
  std::multimap<int64_t, std::string> rows;
  sqlite3* db = nullptr;
  sqlite3_open_v2(path.c_str(), &db, SQLITE_OPEN_READONLY, nullptr);
  sqlite3_busy_timeout(db, 5000);
  sqlite3_stmt* stmt = nullptr;
  if (sqlite3_prepare_v2(db, sql.c_str(), -1, &stmt, nullptr) == SQLITE_OK) {
    while (sqlite3_step(stmt) == SQLITE_ROW) {
      std::string row;
      for (int c = 1; c < sqlite3_column_count(stmt); ++c) {
        if (std::string(sqlite3_column_name(stmt, c)) == "job_id") continue;
        if (sqlite3_column_type(stmt, c) == SQLITE_FLOAT) {
          row += absl::StrFormat("%.17g|", sqlite3_column_double(stmt, c));
        } else {
          const auto* text = reinterpret_cast<const char*>(sqlite3_column_text(stmt, c));
          row += std::string(text ? text : "NULL") + "|";
        }
      }
      rows.emplace(sqlite3_column_int64(stmt, 0), row);
    }
  } else {
    spdlog::error("chaos: {}: {}", path, sqlite3_errmsg(db));
  }
  sqlite3_finalize(stmt);
  sqlite3_close(db);
  return rows;
}

// Each done job's result (its deterministic columns, tallies and observables) by its
// place in the sweep.
std::map<int64_t, std::string> Results(const std::string& path) {
  std::map<int64_t, std::string> by_ordinal;
  const char* queries[] = {
      "SELECT j.ordinal, r.particles, r.steps, r.time_step_s, r.simulated_time_s, "
      "r.held_mass_kg, r.obstructed, r.overflowed, r.mass_balance_ok, r.kernel_version "
      "FROM results r JOIN jobs j ON j.id = r.job_id WHERE j.state = 'done'",
      "SELECT j.ordinal, t.* FROM tallies t JOIN jobs j ON j.id = t.job_id "
      "ORDER BY j.ordinal, t.group_index",
      "SELECT j.ordinal, o.* FROM observables o JOIN jobs j ON j.id = o.job_id "
      "ORDER BY j.ordinal, o.name"};
  for (const char* sql : queries) {
    for (const auto& [ordinal, row] : Rows(path, sql)) by_ordinal[ordinal] += row + "\n";
  }
  return by_ordinal;
}

// The one integer `sql` selects.
int64_t Scalar(const std::string& path, const std::string& sql) {
  const auto rows = Rows(path, sql);
  return rows.empty() ? -1 : rows.begin()->first;
}

struct Totals {
  int trials = 0, worker_kills = 0, server_kills = 0, zombies = 0, late_refused = 0;
  int lost = 0, doubled = 0, mismatched = 0, tables_different = 0, watch_failed = 0;
  double seconds = 0.0;
  int kills() const { return worker_kills + server_kills; }
  bool clean() const {
    return lost == 0 && doubled == 0 && mismatched == 0 && tables_different == 0 &&
           watch_failed == 0;
  }
};

// The undisturbed run: the results and tables every trial must reproduce.
struct Reference {
  std::map<int64_t, std::string> results;
  std::string tables;
};

class Trial {
 public:
  Trial(const fs::path& dir, uint64_t seed) : dir_(dir), rng_(seed) {
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  // Runs the trial and adds what it saw to `totals`; false if it could not run at all.
  bool Run(const Reference& reference, Totals& totals);

 private:
  std::string Path(const std::string& name) const { return (dir_ / name).string(); }
  bool StartServer(int port);
  void StartWorker();
  void Chaos(double now);
  void Check(const Reference& reference, Totals& totals);
  double Uniform(double lo, double hi) { return std::uniform_real_distribution<>(lo, hi)(rng_); }

  fs::path dir_;
  std::mt19937_64 rng_;
  std::unique_ptr<Process> server_;
  int port_ = 0, server_starts_ = 0, worker_starts_ = 0;
  std::vector<std::unique_ptr<Process>> workers_;
  std::map<size_t, double> stopped_;  // worker index -> when it resumes (steady s)
  int64_t sweep_ = 0;
  int worker_kills_ = 0, server_kills_ = 0, zombies_ = 0;
};

bool Trial::StartServer(int port) {
  fs::remove(Path("port"));
  server_ = std::make_unique<Process>(
      g_server_bin,
      std::vector<std::string>{"--listen", absl::StrFormat("127.0.0.1:%d", port), "--db",
                               Path("results.db"), "--port-file", Path("port"), "--lease-seconds",
                               absl::StrFormat("%g", kLeaseSeconds), "--max-attempts",
                               std::to_string(kMaxAttempts), "--log-level", "info"},
      Path(absl::StrFormat("server-%d.log", ++server_starts_)));
  if (!WaitFor([&] { return fs::exists(Path("port")); }, 30)) return false;
  port_ = std::stoi(ReadAll(Path("port")));
  return true;
}

void Trial::StartWorker() {
  const std::string name = absl::StrFormat("worker-%d", ++worker_starts_);
  workers_.push_back(std::make_unique<Process>(
      g_worker_bin,
      std::vector<std::string>{"--server", absl::StrFormat("127.0.0.1:%d", port_), "--jobs", "1",
                               "--threads", "1", "--name", name, "--log-level", "info"},
      Path(name + ".log")));
}

// One fault, drawn: kill a worker (40 %), kill the server (25 %) or stop a worker past its
// lease (35 %).
void Trial::Chaos(double now) {
  const double draw = Uniform(0, 1);
  std::vector<size_t> alive;
  for (size_t k = 0; k < workers_.size(); ++k) {
    if (workers_[k] && !stopped_.count(k)) alive.push_back(k);
  }
  if (draw < 0.25) {
    server_->Kill(SIGKILL);
    ++server_kills_;
    std::this_thread::sleep_for(std::chrono::duration<double>(Uniform(0.1, 1.5)));
    if (!StartServer(port_)) spdlog::error("chaos: the server did not restart: {}", server_->Log());
  } else if (alive.empty()) {
    return;
  } else if (draw < 0.65) {
    const size_t k = alive[std::uniform_int_distribution<size_t>(0, alive.size() - 1)(rng_)];
    workers_[k]->Kill(SIGKILL);
    ++worker_kills_;
    StartWorker();
  } else {
    const size_t k = alive[std::uniform_int_distribution<size_t>(0, alive.size() - 1)(rng_)];
    workers_[k]->Kill(SIGSTOP);
    stopped_[k] = now + kLeaseSeconds + Uniform(0.5, 2.5);
    ++zombies_;
  }
}

double SteadyNow() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

bool Trial::Run(const Reference& reference, Totals& totals) {
  const auto start = std::chrono::steady_clock::now();
  if (!StartServer(0)) return false;
  for (int k = 0; k < kWorkers; ++k) StartWorker();
  std::ofstream(Path("sweep.yaml")) << kSweep;
  const std::string address = absl::StrFormat("127.0.0.1:%d", port_);
  if (RunCommand(g_cli_bin, {"submit", Path("sweep.yaml"), "--server", address}, Path("submit.out"),
                 Path("client.log")) != 0) {
    return false;
  }
  sweep_ = 1;  // the first sweep of a fresh database
  Process watch(g_cli_bin, {"watch", "1", "--server", address, "--quiet"}, Path("watch.log"));
  double next = SteadyNow() + Uniform(1.0, 4.0);
  const double give_up = SteadyNow() + 600;
  int watch_code = -1;
  while ((watch_code = watch.Wait(0)) == -1 && SteadyNow() < give_up) {
    const double now = SteadyNow();
    for (auto it = stopped_.begin(); it != stopped_.end();) {
      if (it->second > now) {
        ++it;
        continue;
      }
      workers_[it->first]->Kill(SIGCONT);
      it = stopped_.erase(it);
    }
    if (now >= next) {
      Chaos(now);
      next = SteadyNow() + Uniform(1.0, 4.0);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  for (const auto& [k, when] : stopped_) workers_[k]->Kill(SIGCONT);
  totals.watch_failed += watch_code != 0;
  Check(reference, totals);
  workers_.clear();
  server_.reset();
  totals.seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return true;
}

// Counts `pattern`'s first group per value over the logs whose names start with `prefix`.
std::map<std::string, int> CountInLogs(const fs::path& dir, const std::string& prefix,
                                       const std::regex& pattern) {
  std::map<std::string, int> counts;
  for (const auto& entry : fs::directory_iterator(dir)) {
    if (entry.path().filename().string().rfind(prefix, 0) != 0) continue;
    const std::string text = ReadAll(entry.path().string());
    for (std::sregex_iterator m(text.begin(), text.end(), pattern), end; m != end; ++m) {
      ++counts[(*m)[1]];
    }
  }
  return counts;
}

void Trial::Check(const Reference& reference, Totals& totals) {
  const std::string address = absl::StrFormat("127.0.0.1:%d", port_);
  std::string tables;
  for (const char* kind : {"extraction", "bias", "delimitation"}) {
    RunCommand(g_cli_bin, {"table", kind, "1", "--server", address, "--format", "csv"},
               Path("table.out"), Path("client.log"));
    tables += ReadAll(Path("table.out"));
  }
  const std::map<int64_t, std::string> results = Results(Path("results.db"));
  int lost = 0, doubled = 0, mismatched = 0;
  for (const auto& [ordinal, expected] : reference.results) {
    const auto it = results.find(ordinal);
    if (it == results.end()) {
      ++lost;
    } else if (it->second != expected) {
      ++mismatched;
    }
  }
  // Done more than once: a second accepted report of a job in the workers' logs, or a
  // second result row (the schema's key forbids it; counted all the same).
  for (const auto& [job, n] : CountInLogs(dir_, "worker-", std::regex(R"(job (\d+) done in)"))) {
    doubled += n > 1;
  }
  doubled += static_cast<int>(
      Scalar(Path("results.db"), "SELECT COUNT(*) - COUNT(DISTINCT job_id) FROM results"));
  int late = 0;
  for (const auto& [job, n] :
       CountInLogs(dir_, "server-", std::regex(R"(report for job (\d+) ignored: stale)"))) {
    late += n;
  }
  const bool same_tables = tables == reference.tables;
  spdlog::info(
      "chaos: trial {}: {} kills ({} workers, {} server), {} zombies ({} late reports refused); "
      "lost {}, doubled {}, mismatched {}, tables {}",
      totals.trials + 1, worker_kills_ + server_kills_, worker_kills_, server_kills_, zombies_,
      late, lost, doubled, mismatched, same_tables ? "equal" : "DIFFERENT");
  if (lost + doubled + mismatched > 0 || !same_tables) {
    spdlog::error("chaos: logs kept in {}", dir_.string());
  }
  totals.worker_kills += worker_kills_;
  totals.server_kills += server_kills_;
  totals.zombies += zombies_;
  totals.late_refused += late;
  totals.lost += lost;
  totals.doubled += doubled;
  totals.mismatched += mismatched;
  totals.tables_different += !same_tables;
  ++totals.trials;
}

std::optional<Reference> RunReference(const fs::path& dir) {
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::ofstream((dir / "sweep.yaml").string()) << kSweep;
  const std::string db = (dir / "reference.db").string();
  Reference reference;
  if (RunCommand(g_cli_bin,
                 {"run", (dir / "sweep.yaml").string(), "--db", db, "--jobs", "2", "--quiet",
                  "--format", "csv"},
                 (dir / "run.out").string(), (dir / "run.log").string()) != 0) {
    spdlog::error("chaos: the undisturbed run failed: {}", ReadAll((dir / "run.log").string()));
    return std::nullopt;
  }
  reference.tables = ReadAll((dir / "run.out").string());
  reference.results = Results(db);
  if (static_cast<int>(reference.results.size()) != kJobs) {
    spdlog::error("chaos: the undisturbed run has {} results of {}", reference.results.size(),
                  kJobs);
    return std::nullopt;
  }
  return reference;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"crosscut_chaos: randomized kills, restarts and zombies against the sweep service"};
  int trials = 10;
  uint64_t seed = 1;
  std::string format = "table", scratch = (fs::temp_directory_path() / "crosscut_chaos").string();
  app.add_option("--trials", trials, "trials to run")->check(CLI::Range(1, 100000));
  app.add_option("--seed", seed, "seed of the fault schedule (trial k uses seed + k)");
  app.add_option("--format", format, "table or json")->check(CLI::IsMember({"table", "json"}));
  app.add_option("--scratch", scratch, "directory for the trials' databases and logs");
  std::string bin_dir;
  app.add_option(
      "--bin-dir", bin_dir,
      "take crosscut-server, crosscut-worker and crosscut from here (default: the build's)");
  CLI11_PARSE(app, argc, argv);
  // The trials' lines to stderr: stdout is the summary (--format json: only the JSON).
  spdlog::set_default_logger(spdlog::stderr_color_mt("chaos"));
  if (!bin_dir.empty()) {
    g_server_bin = (fs::path(bin_dir) / "crosscut-server").string();
    g_worker_bin = (fs::path(bin_dir) / "crosscut-worker").string();
    g_cli_bin = (fs::path(bin_dir) / "crosscut").string();
  }
  const fs::path dir = fs::path(scratch) / std::to_string(::getpid());
  const std::optional<Reference> reference = RunReference(dir / "reference");
  if (!reference) return 1;
  Totals totals;
  for (int k = 0; k < trials; ++k) {
    Trial trial(dir / absl::StrFormat("trial-%d", k + 1), seed + k);
    if (!trial.Run(*reference, totals)) {
      spdlog::error("chaos: trial {} could not start; logs in {}", k + 1, dir.string());
      return 1;
    }
    if (totals.clean()) fs::remove_all(dir / absl::StrFormat("trial-%d", k + 1));
  }
  const int64_t jobs = int64_t{kJobs} * totals.trials;
  if (format == "json") {
    std::cout << absl::StrFormat(
        "{\"trials\": %d, \"jobs\": %d, \"kills\": %d, \"worker_kills\": %d, \"server_kills\": %d, "
        "\"zombies\": %d, \"late_reports_refused\": %d, \"lost\": %d, \"doubled\": %d, "
        "\"mismatched\": %d, \"tables_different\": %d, \"watch_failed\": %d, \"wall_s\": %.1f}\n",
        totals.trials, jobs, totals.kills(), totals.worker_kills, totals.server_kills,
        totals.zombies, totals.late_refused, totals.lost, totals.doubled, totals.mismatched,
        totals.tables_different, totals.watch_failed, totals.seconds);
  } else {
    std::cout << absl::StrFormat(
        "trials %d (%d jobs), kills %d (%d workers, %d server), zombies %d (%d late reports "
        "refused)\nlost %d, doubled %d, mismatched %d, tables different %d, watch failed %d; "
        "%.0f s\n",
        totals.trials, jobs, totals.kills(), totals.worker_kills, totals.server_kills,
        totals.zombies, totals.late_refused, totals.lost, totals.doubled, totals.mismatched,
        totals.tables_different, totals.watch_failed, totals.seconds);
  }
  if (totals.clean()) fs::remove_all(dir);
  return totals.clean() ? 0 : 1;
}
