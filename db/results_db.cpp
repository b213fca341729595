#include "db/results_db.h"

#include <sqlite3.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <random>

#include "absl/strings/str_format.h"
#include "common/constant_time.h"
#include "db/file_checks.h"
#include "db/migrations.h"
#include "db/sqlite_statement.h"

namespace crosscut::db {
namespace {

using sqlite::Exec;
using sqlite::SqlError;
using sqlite::Statement;
using sqlite::Transaction;

// The tally columns of a delimitation, in dem::scenario::kDelimitationFields' order:
// "ideal_mass_kg, delimited_mass_kg, ..., gained_count".
const std::string& DelimitationColumns() {
  static const std::string columns = [] {
    std::string joined;
    for (const dem::scenario::DelimitationField& f : dem::scenario::kDelimitationFields) {
      if (!joined.empty()) joined += ", ";
      joined += f.name;
    }
    return joined;
  }();
  return columns;
}

// Binds a group's delimitation to the next columns, NULL for a group without one.
void BindDelimitation(Statement& t, const std::optional<DelimitationRow>& d) {
  for (const dem::scenario::DelimitationField& f : dem::scenario::kDelimitationFields) {
    if (!d) {
      t.BindNull();
    } else if (f.mass) {
      t.Bind((*d).*f.mass);
    } else {
      t.Bind((*d).*f.count);
    }
  }
}

// Reads a delimitation from the columns from `first` on.
DelimitationRow ReadDelimitation(const Statement& t, int first) {
  DelimitationRow d;
  int column = first;
  for (const dem::scenario::DelimitationField& f : dem::scenario::kDelimitationFields) {
    if (f.mass) {
      d.*f.mass = t.Real(column++);
    } else {
      d.*f.count = t.Int(column++);
    }
  }
  return d;
}

std::string NewToken(int attempt) {
  static thread_local std::mt19937_64 rng(std::random_device{}());
  return absl::StrFormat("%d-%016x%016x", attempt, rng(), rng());
}

}  // namespace

Clock SystemClock() {
  return [] {
    return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch())
        .count();
  };
}

const char* OutcomeName(Outcome outcome) {
  switch (outcome) {
    case Outcome::kAccepted:
      return "accepted";
    case Outcome::kStaleAttempt:
      return "stale attempt: the lease belongs to another attempt or expired";
    case Outcome::kAlreadyReported:
      return "already reported: the job is done";
    case Outcome::kCancelled:
      return "cancelled: the job is no longer wanted";
    case Outcome::kUnknownJob:
      return "unknown job";
  }
  return "?";
}

absl::StatusOr<std::unique_ptr<ResultsDb>> ResultsDb::Open(const std::string& path, Clock clock,
                                                           const OpenOptions& options) {
  sqlite3* handle = nullptr;
  if (sqlite3_open_v2(path.c_str(), &handle, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE, nullptr) !=
      SQLITE_OK) {
    const std::string message = handle ? sqlite3_errmsg(handle) : "out of memory";
    sqlite3_close(handle);
    return absl::UnavailableError(absl::StrFormat("results db: cannot open %s: %s", path, message));
  }
  std::unique_ptr<ResultsDb> db(new ResultsDb(handle, std::move(clock)));
  sqlite3_busy_timeout(handle, 5000);
  // Before anything writes to it: a foreign or damaged file is left as it was.
  if (absl::Status s = CheckIsResultsDb(handle, path, static_cast<int>(Migrations().size()));
      !s.ok()) {
    return s;
  }
  if (absl::Status s = CheckIntegrity(handle, path); !s.ok()) return s;
  if (options.max_mib > 0) {
    Statement page_size(handle, "PRAGMA page_size");
    const double bytes = page_size.Step() ? static_cast<double>(page_size.Int(0)) : 4096.0;
    const int64_t pages =
        std::max<int64_t>(1, static_cast<int64_t>(options.max_mib * 1048576.0 / bytes));
    if (absl::Status s = Exec(handle, absl::StrFormat("PRAGMA max_page_count=%d", pages).c_str());
        !s.ok()) {
      return s;
    }
  }
  // WAL lets dashboards read while the server writes; NORMAL sync keeps every committed
  // transaction across a process crash (only a power cut can lose the last ones).
  for (const char* pragma :
       {"PRAGMA journal_mode=WAL", "PRAGMA synchronous=NORMAL", "PRAGMA foreign_keys=ON"}) {
    if (absl::Status s = Exec(handle, pragma); !s.ok()) return s;
  }
  if (absl::Status s = db->Migrate(); !s.ok()) return s;
  if (absl::Status s = StampApplicationId(handle); !s.ok()) return s;
  return db;
}

ResultsDb::~ResultsDb() { sqlite3_close(db_); }

int ResultsDb::schema_version() {
  std::lock_guard lock(mutex_);
  Statement q(db_, "PRAGMA user_version");
  return q.Step() ? static_cast<int>(q.Int(0)) : -1;
}

absl::Status ResultsDb::Migrate() {
  Statement q(db_, "PRAGMA user_version");
  const int current = q.Step() ? static_cast<int>(q.Int(0)) : 0;
  for (const Migration& m : Migrations()) {
    if (m.version <= current) continue;
    Transaction tx(db_);
    if (!tx.status().ok()) return tx.status();
    if (absl::Status s = Exec(db_, m.sql); !s.ok()) return s;
    if (absl::Status s = Exec(db_, absl::StrFormat("PRAGMA user_version=%d", m.version).c_str());
        !s.ok()) {
      return s;
    }
    if (absl::Status s = tx.Commit(); !s.ok()) return s;
  }
  return absl::OkStatus();
}

absl::Status ResultsDb::CopyToTwins(int64_t source, const std::string& job_key) {
  if (reuse_kernel_.empty()) return absl::OkStatus();
  std::vector<int64_t> twins;
  {
    Statement q(db_,
                "SELECT j.id FROM jobs j, results r WHERE j.job_key = ? AND j.state = 'queued' "
                "AND r.job_id = ? AND r.kernel_version = ?");
    q.Bind(job_key).Bind(source).Bind(reuse_kernel_);
    while (q.Step()) twins.push_back(q.Int(0));
    if (!q.status().ok()) return q.status();
  }
  const double now = clock_();
  for (int64_t twin : twins) {
    Statement result(
        db_,
        "INSERT INTO results(job_id, attempt, worker, kernel_version, spec_hash, job_key, "
        "seed, particles, steps, time_step_s, simulated_time_s, wall_seconds, obstructed, "
        "overflowed, held_mass_kg, mass_balance_ok, flowed, static_reached) "
        "SELECT ?, 0, 'reused: job ' || r.job_id, r.kernel_version, s.spec_hash, r.job_key, "
        "r.seed, r.particles, r.steps, r.time_step_s, r.simulated_time_s, r.wall_seconds, "
        "r.obstructed, r.overflowed, r.held_mass_kg, r.mass_balance_ok, r.flowed, "
        "r.static_reached FROM results r, jobs j JOIN sweeps s ON s.id = j.sweep_id "
        "WHERE r.job_id = ? AND j.id = ?");
    result.Bind(twin).Bind(source).Bind(twin);
    if (absl::Status s = result.Run(); !s.ok()) return s;
    static const std::string copy_tallies =
        "INSERT INTO tallies(job_id, group_index, diameter_mm, simulated_diameter_mm, "
        "grade_g_t, lot_mass_kg, lot_count, sample_mass_kg, sample_count, " +
        DelimitationColumns() +
        ") SELECT ?, group_index, diameter_mm, simulated_diameter_mm, grade_g_t, lot_mass_kg, "
        "lot_count, sample_mass_kg, sample_count, " +
        DelimitationColumns() + " FROM tallies WHERE job_id = ?";
    Statement tallies(db_, copy_tallies.c_str());
    tallies.Bind(twin).Bind(source);
    if (absl::Status s = tallies.Run(); !s.ok()) return s;
    Statement observables(db_,
                          "INSERT INTO observables(job_id, name, value) "
                          "SELECT ?, name, value FROM observables WHERE job_id = ?");
    observables.Bind(twin).Bind(source);
    if (absl::Status s = observables.Run(); !s.ok()) return s;
    Statement mark(db_,
                   "UPDATE jobs SET state = 'done', progress = 1, updated_at = ? WHERE id = ?");
    mark.Bind(now).Bind(twin);
    if (absl::Status s = mark.Run(); !s.ok()) return s;
  }
  return absl::OkStatus();
}

absl::StatusOr<int64_t> ResultsDb::CreateSweep(const NewSweep& sweep) {
  std::lock_guard lock(mutex_);
  Transaction tx(db_);
  if (!tx.status().ok()) return tx.status();
  Statement insert(db_,
                   "INSERT INTO sweeps(name, scenario, scale, spec_yaml, spec_hash) "
                   "VALUES (?, ?, ?, ?, ?)");
  insert.Bind(sweep.name)
      .Bind(sweep.scenario)
      .Bind(sweep.scale)
      .Bind(sweep.spec_yaml)
      .Bind(sweep.spec_hash);
  if (absl::Status s = insert.Run(); !s.ok()) return s;
  const int64_t id = sqlite3_last_insert_rowid(db_);
  const double now = clock_();
  int ordinal = 0;
  for (const NewJob& job : sweep.jobs) {
    Statement j(
        db_,
        "INSERT INTO jobs(sweep_id, ordinal, scenario, parameter, level, level_value, "
        "replicate, seed, job_key, spec, updated_at) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)");
    j.Bind(id)
        .Bind(ordinal++)
        .Bind(job.scenario.empty() ? sweep.scenario : job.scenario)
        .Bind(job.parameter)
        .Bind(job.level)
        .Bind(job.level_value)
        .Bind(job.replicate)
        .Bind(job.seed)
        .Bind(job.job_key)
        .BindBlob(job.spec)
        .Bind(now);
    if (absl::Status s = j.Run(); !s.ok()) return s;
  }
  // Jobs some earlier sweep has already run with this kernel are done at once.
  if (!reuse_kernel_.empty()) {
    std::vector<std::pair<int64_t, std::string>> sources;
    Statement q(db_,
                "SELECT MIN(d.id), d.job_key FROM jobs n JOIN jobs d ON d.job_key = n.job_key "
                "AND d.state = 'done' JOIN results r ON r.job_id = d.id AND r.kernel_version = ? "
                "WHERE n.sweep_id = ? AND n.state = 'queued' GROUP BY d.job_key");
    q.Bind(reuse_kernel_).Bind(id);
    while (q.Step()) sources.emplace_back(q.Int(0), q.Text(1));
    if (!q.status().ok()) return q.status();
    for (const auto& [source, key] : sources) {
      if (absl::Status s = CopyToTwins(source, key); !s.ok()) return s;
    }
  }
  if (absl::Status s = tx.Commit(); !s.ok()) return s;
  return id;
}

absl::StatusOr<int> ResultsDb::ExpireLocked(const LeasePolicy& policy) {
  const double now = clock_();
  // While the database is full no heartbeat can be recorded: a lease counts as expired
  // only a lease's length after the last full write, so that its worker, heartbeating
  // all along, renews it once there is room and its result is not run again.
  if (now - last_full_at_ < policy.lease_seconds) return 0;
  Statement fail(
      db_,
      "UPDATE jobs SET state = 'failed', lease_token = NULL, lease_deadline = NULL, "
      "failure = printf('lease expired %d times (last worker %s); attempts capped at %d', "
      "attempts, worker, ?), updated_at = ? "
      "WHERE state = 'leased' AND lease_deadline < ? AND attempts >= ?");
  fail.Bind(policy.max_attempts).Bind(now).Bind(now).Bind(policy.max_attempts);
  if (absl::Status s = fail.Run(); !s.ok()) return s;
  int changed = sqlite3_changes(db_);
  Statement requeue(db_,
                    "UPDATE jobs SET state = 'queued', lease_token = NULL, lease_deadline = NULL, "
                    "progress = 0, updated_at = ? WHERE state = 'leased' AND lease_deadline < ?");
  requeue.Bind(now).Bind(now);
  if (absl::Status s = requeue.Run(); !s.ok()) return s;
  return changed + sqlite3_changes(db_);
}

absl::StatusOr<int> ResultsDb::ExpireLeases(const LeasePolicy& policy) {
  std::lock_guard lock(mutex_);
  Transaction tx(db_);
  if (!tx.status().ok()) return tx.status();
  absl::StatusOr<int> n = ExpireLocked(policy);
  if (!n.ok()) return n.status();
  if (absl::Status s = tx.Commit(); !s.ok()) return s;
  return *n;
}

absl::StatusOr<std::optional<Lease>> ResultsDb::LeaseNext(const std::string& worker,
                                                          const LeasePolicy& policy) {
  std::lock_guard lock(mutex_);
  return NotingFull(LeaseNextLocked(worker, policy));
}

absl::StatusOr<std::optional<Lease>> ResultsDb::LeaseNextLocked(const std::string& worker,
                                                                const LeasePolicy& policy) {
  Transaction tx(db_);
  if (!tx.status().ok()) return tx.status();
  if (absl::StatusOr<int> n = ExpireLocked(policy); !n.ok()) return n.status();
  // The oldest queued job whose twin is not running (that one will give it its result).
  Statement next(
      db_, reuse_kernel_.empty()
               ? "SELECT id, attempts, spec FROM jobs WHERE state = 'queued' ORDER BY id LIMIT 1"
               : "SELECT q.id, q.attempts, q.spec FROM jobs q WHERE q.state = 'queued' AND NOT "
                 "EXISTS (SELECT 1 FROM jobs l WHERE l.job_key = q.job_key AND l.state = 'leased') "
                 "ORDER BY q.id LIMIT 1");
  if (!next.Step()) {
    if (!next.status().ok()) return next.status();
    if (absl::Status s = tx.Commit(); !s.ok()) return s;
    return std::optional<Lease>();
  }
  Lease lease;
  lease.job_id = next.Int(0);
  lease.attempt = static_cast<int>(next.Int(1)) + 1;
  lease.spec = next.Blob(2);
  lease.token = NewToken(lease.attempt);
  const double now = clock_();
  lease.deadline = now + policy.lease_seconds;
  Statement take(db_,
                 "UPDATE jobs SET state = 'leased', attempts = ?, lease_token = ?, "
                 "lease_deadline = ?, worker = ?, progress = 0, updated_at = ? WHERE id = ?");
  take.Bind(lease.attempt)
      .Bind(lease.token)
      .Bind(lease.deadline)
      .Bind(worker)
      .Bind(now)
      .Bind(lease.job_id);
  if (absl::Status s = take.Run(); !s.ok()) return s;
  if (absl::Status s = tx.Commit(); !s.ok()) return s;
  return std::optional<Lease>(lease);
}

absl::StatusOr<Outcome> ResultsDb::CheckLease(int64_t job_id, const std::string& token) {
  Statement q(db_, "SELECT state, lease_token FROM jobs WHERE id = ?");
  q.Bind(job_id);
  if (!q.Step()) {
    if (!q.status().ok()) return q.status();
    return Outcome::kUnknownJob;
  }
  const std::string state = q.Text(0);
  if (state == "done") return Outcome::kAlreadyReported;
  if (state == "cancelled") return Outcome::kCancelled;
  // A lease's token is a secret of the worker that holds it: compared in constant time.
  if (state != "leased" || !SameSecret(q.Text(1), token)) return Outcome::kStaleAttempt;
  return Outcome::kAccepted;
}

absl::StatusOr<Outcome> ResultsDb::Heartbeat(int64_t job_id, const std::string& token,
                                             double progress, const LeasePolicy& policy) {
  std::lock_guard lock(mutex_);
  return NotingFull(HeartbeatLocked(job_id, token, progress, policy));
}

absl::StatusOr<Outcome> ResultsDb::HeartbeatLocked(int64_t job_id, const std::string& token,
                                                   double progress, const LeasePolicy& policy) {
  Transaction tx(db_);
  if (!tx.status().ok()) return tx.status();
  absl::StatusOr<Outcome> outcome = CheckLease(job_id, token);
  if (!outcome.ok() || *outcome != Outcome::kAccepted) return outcome;
  const double now = clock_();
  Statement renew(db_,
                  "UPDATE jobs SET lease_deadline = ?, progress = ?, updated_at = ? WHERE id = ?");
  renew.Bind(now + policy.lease_seconds)
      .Bind(std::clamp(progress, 0.0, 1.0))
      .Bind(now)
      .Bind(job_id);
  if (absl::Status s = renew.Run(); !s.ok()) return s;
  if (absl::Status s = tx.Commit(); !s.ok()) return s;
  return Outcome::kAccepted;
}

absl::StatusOr<Outcome> ResultsDb::ReportDone(int64_t job_id, const std::string& token,
                                              const ResultRow& r) {
  std::lock_guard lock(mutex_);
  return NotingFull(ReportDoneLocked(job_id, token, r));
}

absl::StatusOr<Outcome> ResultsDb::ReportDoneLocked(int64_t job_id, const std::string& token,
                                                    const ResultRow& r) {
  Transaction tx(db_);
  if (!tx.status().ok()) return tx.status();
  absl::StatusOr<Outcome> outcome = CheckLease(job_id, token);
  if (!outcome.ok() || *outcome != Outcome::kAccepted) return outcome;
  const double now = clock_();
  Statement mark(db_,
                 "UPDATE jobs SET state = 'done', progress = 1, lease_token = NULL, "
                 "lease_deadline = NULL, updated_at = ? WHERE id = ?");
  mark.Bind(now).Bind(job_id);
  if (absl::Status s = mark.Run(); !s.ok()) return s;
  Statement insert(db_,
                   "INSERT INTO results(job_id, attempt, worker, kernel_version, spec_hash, "
                   "job_key, seed, particles, steps, time_step_s, simulated_time_s, wall_seconds, "
                   "obstructed, overflowed, held_mass_kg, mass_balance_ok, flowed, static_reached) "
                   "SELECT j.id, j.attempts, j.worker, ?, s.spec_hash, j.job_key, j.seed, ?, ?, ?, "
                   "?, ?, ?, ?, ?, ?, ?, ? FROM jobs j JOIN sweeps s ON s.id = j.sweep_id "
                   "WHERE j.id = ?");
  insert.Bind(r.kernel_version)
      .Bind(r.particles)
      .Bind(r.steps)
      .Bind(r.time_step_s)
      .Bind(r.simulated_time_s)
      .Bind(r.wall_seconds)
      .Bind(r.obstructed)
      .Bind(r.overflowed)
      .Bind(r.held_mass_kg)
      .Bind(r.mass_balance_ok)
      .Bind(r.flowed)
      .Bind(r.static_reached)
      .Bind(job_id);
  if (absl::Status s = insert.Run(); !s.ok()) return s;
  int index = 0;
  for (const GroupRow& g : r.groups) {
    static const std::string insert_tally = [] {
      std::string values = "?, ?, ?, ?, ?, ?, ?, ?, ?";
      for (size_t k = 0; k < dem::scenario::kDelimitationFields.size(); ++k) values += ", ?";
      return "INSERT INTO tallies(job_id, group_index, diameter_mm, simulated_diameter_mm, "
             "grade_g_t, lot_mass_kg, lot_count, sample_mass_kg, sample_count, " +
             DelimitationColumns() + ") VALUES (" + values + ")";
    }();
    Statement t(db_, insert_tally.c_str());
    t.Bind(job_id)
        .Bind(index++)
        .Bind(g.diameter_mm)
        .Bind(g.simulated_diameter_mm > 0 ? g.simulated_diameter_mm : g.diameter_mm)
        .Bind(g.grade_g_t)
        .Bind(g.lot_mass_kg)
        .Bind(g.lot_count)
        .Bind(g.sample_mass_kg)
        .Bind(g.sample_count);
    BindDelimitation(t, g.delimitation);
    if (absl::Status s = t.Run(); !s.ok()) return s;
  }
  for (const auto& [name, value] : r.observables) {
    Statement o(db_, "INSERT INTO observables(job_id, name, value) VALUES (?, ?, ?)");
    o.Bind(job_id).Bind(name);
    if (std::isnan(value))
      o.BindNull();
    else
      o.Bind(value);
    if (absl::Status s = o.Run(); !s.ok()) return s;
  }
  Statement key(db_, "SELECT job_key FROM jobs WHERE id = ?");
  key.Bind(job_id);
  if (key.Step()) {
    if (absl::Status s = CopyToTwins(job_id, key.Text(0)); !s.ok()) return s;
  }
  if (!key.status().ok()) return key.status();
  if (absl::Status s = tx.Commit(); !s.ok()) return s;
  return Outcome::kAccepted;
}

absl::StatusOr<Outcome> ResultsDb::ReportFailed(int64_t job_id, const std::string& token,
                                                const std::string& reason) {
  std::lock_guard lock(mutex_);
  return NotingFull(ReportFailedLocked(job_id, token, reason));
}

absl::StatusOr<Outcome> ResultsDb::ReportFailedLocked(int64_t job_id, const std::string& token,
                                                      const std::string& reason) {
  Transaction tx(db_);
  if (!tx.status().ok()) return tx.status();
  absl::StatusOr<Outcome> outcome = CheckLease(job_id, token);
  if (!outcome.ok() || *outcome != Outcome::kAccepted) return outcome;
  Statement mark(db_,
                 "UPDATE jobs SET state = 'failed', failure = ?, lease_token = NULL, "
                 "lease_deadline = NULL, updated_at = ? WHERE id = ?");
  mark.Bind(reason).Bind(clock_()).Bind(job_id);
  if (absl::Status s = mark.Run(); !s.ok()) return s;
  if (absl::Status s = tx.Commit(); !s.ok()) return s;
  return Outcome::kAccepted;
}

absl::StatusOr<Outcome> ResultsDb::ReturnLease(int64_t job_id, const std::string& token) {
  std::lock_guard lock(mutex_);
  return NotingFull(ReturnLeaseLocked(job_id, token));
}

absl::StatusOr<Outcome> ResultsDb::ReturnLeaseLocked(int64_t job_id, const std::string& token) {
  Transaction tx(db_);
  if (!tx.status().ok()) return tx.status();
  absl::StatusOr<Outcome> outcome = CheckLease(job_id, token);
  if (!outcome.ok() || *outcome != Outcome::kAccepted) return outcome;
  // A returned lease does not count as an attempt: the worker left, the job did not fail.
  Statement back(db_,
                 "UPDATE jobs SET state = 'queued', attempts = attempts - 1, lease_token = NULL, "
                 "lease_deadline = NULL, progress = 0, updated_at = ? WHERE id = ?");
  back.Bind(clock_()).Bind(job_id);
  if (absl::Status s = back.Run(); !s.ok()) return s;
  if (absl::Status s = tx.Commit(); !s.ok()) return s;
  return Outcome::kAccepted;
}

absl::Status ResultsDb::SweepExists(int64_t sweep_id) {
  Statement q(db_, "SELECT 1 FROM sweeps WHERE id = ?");
  q.Bind(sweep_id);
  if (q.Step()) return absl::OkStatus();
  if (!q.status().ok()) return q.status();
  return absl::NotFoundError(absl::StrFormat("sweep_id=%d: no such sweep", sweep_id));
}

absl::Status ResultsDb::CancelSweep(int64_t sweep_id) {
  std::lock_guard lock(mutex_);
  Transaction tx(db_);
  if (!tx.status().ok()) return tx.status();
  if (absl::Status s = SweepExists(sweep_id); !s.ok()) return s;
  Statement mark(db_, "UPDATE sweeps SET cancelled = 1 WHERE id = ?");
  mark.Bind(sweep_id);
  if (absl::Status s = mark.Run(); !s.ok()) return s;
  Statement jobs(db_,
                 "UPDATE jobs SET state = 'cancelled', lease_token = NULL, lease_deadline = NULL, "
                 "updated_at = ? WHERE sweep_id = ? AND state IN ('queued', 'leased')");
  jobs.Bind(clock_()).Bind(sweep_id);
  if (absl::Status s = jobs.Run(); !s.ok()) return s;
  return tx.Commit();
}

absl::StatusOr<SweepSummary> ResultsDb::SummaryLocked(int64_t sweep_id) {
  Statement q(db_,
              "SELECT s.id, s.name, s.scenario, s.scale, s.created_at, s.spec_hash, s.cancelled, "
              "COUNT(j.id), TOTAL(j.state = 'queued'), TOTAL(j.state = 'leased'), "
              "TOTAL(j.state = 'done'), TOTAL(j.state = 'failed'), TOTAL(j.state = 'cancelled'), "
              "TOTAL(CASE WHEN j.state = 'leased' THEN j.progress END) "
              "FROM sweeps s LEFT JOIN jobs j ON j.sweep_id = s.id WHERE s.id = ? GROUP BY s.id");
  q.Bind(sweep_id);
  if (!q.Step()) {
    if (!q.status().ok()) return q.status();
    return absl::NotFoundError(absl::StrFormat("sweep_id=%d: no such sweep", sweep_id));
  }
  SweepSummary s;
  s.id = q.Int(0);
  s.name = q.Text(1);
  s.scenario = q.Text(2);
  s.scale = q.Text(3);
  s.created_at = q.Text(4);
  s.spec_hash = q.Text(5);
  s.cancelled = q.Int(6) != 0;
  s.jobs = q.Int(7);
  s.queued = static_cast<int64_t>(q.Real(8));
  s.leased = static_cast<int64_t>(q.Real(9));
  s.done = static_cast<int64_t>(q.Real(10));
  s.failed = static_cast<int64_t>(q.Real(11));
  s.cancelled_jobs = static_cast<int64_t>(q.Real(12));
  s.running_progress = q.Real(13);
  Statement mean(db_,
                 "SELECT AVG(r.wall_seconds) FROM results r JOIN jobs j ON j.id = r.job_id "
                 "WHERE j.sweep_id = ?");
  mean.Bind(sweep_id);
  if (mean.Step()) s.mean_job_seconds = mean.Real(0);
  Statement failures(db_,
                     "SELECT id, parameter, level, replicate, failure FROM jobs "
                     "WHERE sweep_id = ? AND state = 'failed' ORDER BY id LIMIT 20");
  failures.Bind(sweep_id);
  while (failures.Step()) {
    s.failures.push_back(absl::StrFormat("job %d (%s=%s, replicate %d): %s", failures.Int(0),
                                         failures.Text(1), failures.Text(2), failures.Int(3),
                                         failures.Text(4)));
  }
  return s;
}

absl::StatusOr<SweepSummary> ResultsDb::GetSweep(int64_t sweep_id) {
  std::lock_guard lock(mutex_);
  return SummaryLocked(sweep_id);
}

absl::StatusOr<std::vector<SweepSummary>> ResultsDb::ListSweeps() {
  std::lock_guard lock(mutex_);
  std::vector<int64_t> ids;
  Statement q(db_, "SELECT id FROM sweeps ORDER BY id");
  while (q.Step()) ids.push_back(q.Int(0));
  if (!q.status().ok()) return q.status();
  std::vector<SweepSummary> out;
  for (int64_t id : ids) {
    absl::StatusOr<SweepSummary> s = SummaryLocked(id);
    if (!s.ok()) return s.status();
    out.push_back(*std::move(s));
  }
  return out;
}

absl::StatusOr<std::vector<ExtractionRow>> ResultsDb::Extraction(int64_t sweep_id) {
  std::lock_guard lock(mutex_);
  if (absl::Status s = SweepExists(sweep_id); !s.ok()) return s;
  Statement q(db_,
              "SELECT parameter, level, diameter_mm, mean_pct, sd_pct, n, lot_count, sample_count "
              "FROM v_extraction WHERE sweep_id = ? ORDER BY first_ordinal, group_index");
  q.Bind(sweep_id);
  std::vector<ExtractionRow> rows;
  while (q.Step()) {
    rows.push_back({q.Text(0), q.Text(1), q.Real(2), q.Real(3), q.IsNull(4) ? NAN : q.Real(4),
                    q.Int(5), q.Int(6), q.Int(7)});
  }
  if (!q.status().ok()) return q.status();
  return rows;
}

absl::StatusOr<std::vector<DelimitationPoolRow>> ResultsDb::Delimitation(int64_t sweep_id) {
  std::lock_guard lock(mutex_);
  if (absl::Status s = SweepExists(sweep_id); !s.ok()) return s;
  Statement q(db_,
              "SELECT parameter, level, diameter_mm, delimitation_pct, retention_pct, "
              "ballistic_count, delimited_count, turned_away_at_edges_count, "
              "turned_away_in_clear_count, gained_count, n FROM v_delimitation "
              "WHERE sweep_id = ? ORDER BY first_ordinal, group_index");
  q.Bind(sweep_id);
  std::vector<DelimitationPoolRow> rows;
  while (q.Step()) {
    rows.push_back({q.Text(0), q.Text(1), q.Real(2), q.Real(3), q.IsNull(4) ? NAN : q.Real(4),
                    q.Int(5), q.Int(6), q.Int(7), q.Int(8), q.Int(9), q.Int(10)});
  }
  if (!q.status().ok()) return q.status();
  return rows;
}

absl::StatusOr<std::vector<BiasRow>> ResultsDb::Bias(int64_t sweep_id) {
  std::lock_guard lock(mutex_);
  if (absl::Status s = SweepExists(sweep_id); !s.ok()) return s;
  Statement q(db_,
              "SELECT parameter, level, lot_grade_g_t, sample_grade_g_t, bias_mean_pct, "
              "bias_sd_pct, n FROM v_bias WHERE sweep_id = ? ORDER BY first_ordinal");
  q.Bind(sweep_id);
  std::vector<BiasRow> rows;
  while (q.Step()) {
    rows.push_back({q.Text(0), q.Text(1), q.Real(2), q.Real(3), q.Real(4),
                    q.IsNull(5) ? NAN : q.Real(5), q.Int(6)});
  }
  if (!q.status().ok()) return q.status();
  return rows;
}

absl::StatusOr<std::vector<JobRow>> ResultsDb::Jobs(int64_t sweep_id) {
  std::lock_guard lock(mutex_);
  if (absl::Status s = SweepExists(sweep_id); !s.ok()) return s;
  Statement q(db_,
              "SELECT j.id, j.sweep_id, j.ordinal, j.replicate, j.attempts, j.parameter, j.level, "
              "j.state, COALESCE(j.failure, ''), j.spec, j.seed, r.job_id IS NOT NULL, "
              "r.kernel_version, r.particles, r.steps, r.time_step_s, r.simulated_time_s, "
              "r.wall_seconds, r.obstructed, r.overflowed, r.held_mass_kg, r.mass_balance_ok, "
              "r.flowed, r.static_reached, j.scenario "
              "FROM jobs j LEFT JOIN results r ON r.job_id = j.id WHERE j.sweep_id = ? "
              "ORDER BY j.ordinal");
  q.Bind(sweep_id);
  std::vector<JobRow> rows;
  while (q.Step()) {
    JobRow row;
    row.id = q.Int(0);
    row.sweep_id = q.Int(1);
    row.ordinal = static_cast<int>(q.Int(2));
    row.replicate = static_cast<int>(q.Int(3));
    row.attempts = static_cast<int>(q.Int(4));
    row.parameter = q.Text(5);
    row.level = q.Text(6);
    row.state = q.Text(7);
    row.failure = q.Text(8);
    row.spec = q.Blob(9);
    row.seed = static_cast<uint64_t>(q.Int(10));
    row.scenario = q.Text(24);
    if (q.Int(11) != 0) {
      ResultRow r;
      r.kernel_version = q.Text(12);
      r.particles = q.Int(13);
      r.steps = q.Int(14);
      r.time_step_s = q.Real(15);
      r.simulated_time_s = q.Real(16);
      r.wall_seconds = q.Real(17);
      r.obstructed = q.Int(18) != 0;
      r.overflowed = q.Int(19) != 0;
      r.held_mass_kg = q.Real(20);
      r.mass_balance_ok = q.Int(21) != 0;
      r.flowed = q.Int(22) != 0;
      r.static_reached = q.Int(23) != 0;
      row.result = std::move(r);
    }
    rows.push_back(std::move(row));
  }
  if (!q.status().ok()) return q.status();
  for (JobRow& row : rows) {
    if (!row.result) continue;
    static const std::string select_tallies =
        "SELECT diameter_mm, grade_g_t, lot_mass_kg, sample_mass_kg, lot_count, "
        "sample_count, simulated_diameter_mm, " +
        DelimitationColumns() + " FROM tallies WHERE job_id = ? ORDER BY group_index";
    Statement t(db_, select_tallies.c_str());
    t.Bind(row.id);
    while (t.Step()) {
      row.result->groups.push_back({t.Real(0), t.Real(1), t.Real(2), t.Real(3), t.Int(4), t.Int(5),
                                    t.Real(6), std::nullopt});
      if (!t.IsNull(7)) {
        row.result->groups.back().delimitation = ReadDelimitation(t, 7);
      }
    }
    Statement o(db_, "SELECT name, value FROM observables WHERE job_id = ? ORDER BY name");
    o.Bind(row.id);
    while (o.Step()) row.result->observables.emplace_back(o.Text(0), o.IsNull(1) ? NAN : o.Real(1));
  }
  return rows;
}

}  // namespace crosscut::db
