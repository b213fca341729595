#pragma once
// The results database: sweeps, their jobs and the jobs' results, in one SQLite file
// that the server alone writes (WAL, busy timeout, one transaction per state change).
// Knows nothing of DEM physics or of RPC: jobs carry their spec as an opaque blob.
// Time is injected, so lease expiry is tested without sleeping.
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "db/loop_records.h"
#include "dem/scenarios/delimitation.h"

struct sqlite3;

namespace crosscut::db {

// Seconds since the Unix epoch.
using Clock = std::function<double()>;
Clock SystemClock();

struct NewJob {
  std::string scenario, parameter, level;
  std::optional<double> level_value;
  int replicate = 1;
  uint64_t seed = 1;
  std::string job_key;
  std::string spec;  // serialized JobSpec
};

struct NewSweep {
  std::string name, scenario, scale, spec_yaml, spec_hash;
  std::vector<NewJob> jobs;
};

struct Lease {
  int64_t job_id = 0;
  int attempt = 0;
  std::string token;
  std::string spec;
  double deadline = 0.0;
};

// A cutter group's delimitation: the scenario's own record (a plain struct, header only),
// one tally column per entry of dem::scenario::kDelimitationFields.
using DelimitationRow = dem::scenario::DelimitationOutcome;

struct GroupRow {
  double diameter_mm = 0, grade_g_t = 0, lot_mass_kg = 0, sample_mass_kg = 0;
  int64_t lot_count = 0, sample_count = 0;
  double simulated_diameter_mm = 0;
  std::optional<DelimitationRow> delimitation;  // cutter jobs (schema 2 on); NULL columns else
};

struct ResultRow {
  std::string kernel_version;
  int64_t particles = 0, steps = 0;
  double time_step_s = 0, simulated_time_s = 0, wall_seconds = 0, held_mass_kg = 0;
  bool obstructed = false, overflowed = false, mass_balance_ok = true, flowed = true,
       static_reached = true;
  std::vector<GroupRow> groups;
  std::vector<std::pair<std::string, double>> observables;
};

// What became of a worker's call. Only kAccepted changed the database.
enum class Outcome { kAccepted, kStaleAttempt, kAlreadyReported, kCancelled, kUnknownJob };
const char* OutcomeName(Outcome outcome);

struct SweepSummary {
  int64_t id = 0;
  std::string name, scenario, scale, created_at, spec_hash;
  bool cancelled = false;
  int64_t jobs = 0, queued = 0, leased = 0, done = 0, failed = 0, cancelled_jobs = 0;
  double running_progress = 0.0, mean_job_seconds = 0.0;
  std::vector<std::string> failures;
  bool finished() const { return queued == 0 && leased == 0; }
};

struct ExtractionRow {
  std::string parameter, level;
  double diameter_mm = 0, mean_pct = 0, sd_pct = 0;
  int64_t n = 0;
  int64_t lot_count = 0, sample_count = 0;  // particles behind it, summed over the replicates
};

struct DelimitationPoolRow {
  std::string parameter, level;
  double diameter_mm = 0, delimitation_pct = 0, retention_pct = 0;  // retention NaN: none
  int64_t ballistic_count = 0, delimited_count = 0, turned_away_at_edges_count = 0,
          turned_away_in_clear_count = 0, gained_count = 0, n = 0;
};

struct BiasRow {
  std::string parameter, level;
  double lot_grade_g_t = 0, sample_grade_g_t = 0, bias_mean_pct = 0, bias_sd_pct = 0;
  int64_t n = 0;
};

struct JobRow {
  int64_t id = 0, sweep_id = 0;
  int ordinal = 0, replicate = 0, attempts = 0;
  std::string scenario, parameter, level, state, failure, spec;
  uint64_t seed = 0;
  std::optional<ResultRow> result;
};

struct LeasePolicy {
  double lease_seconds = 30.0;  // a heartbeat renews the lease for this long
  int max_attempts = 3;         // leases a job may get before it fails
};

// Jobs are deterministic in their key (scenario, parameters, scale, model, seed), so a
// job whose twin is done with this kernel takes a copy of its result instead of running
// (at submission, or when the twin reports), and a job whose twin is running waits for it.
// Empty: never reuse.

struct OpenOptions {
  // > 0: the database may grow to this many MiB (SQLite's max_page_count), a quota for a
  // shared disk; a write past it is refused as a full disk is (ResourceExhausted).
  double max_mib = 0.0;
};

class ResultsDb {
 public:
  // Opens (creating if needed) and migrates to the latest schema. A file that is not a
  // crosscut database, has a newer schema or fails PRAGMA integrity_check is refused,
  // named, and left as it was (db/file_checks.h).
  static absl::StatusOr<std::unique_ptr<ResultsDb>> Open(const std::string& path,
                                                         Clock clock = SystemClock(),
                                                         const OpenOptions& options = {});
  // The kernel whose results may be copied to identical jobs (see above).
  void set_reuse_kernel(std::string kernel_version) { reuse_kernel_ = std::move(kernel_version); }
  ~ResultsDb();
  ResultsDb(const ResultsDb&) = delete;
  ResultsDb& operator=(const ResultsDb&) = delete;

  int schema_version();

  // The sweep and all its jobs, in one transaction.
  absl::StatusOr<int64_t> CreateSweep(const NewSweep& sweep);

  // Expired leases first go back to the queue (or fail after max_attempts); then the
  // oldest queued job is leased. nullopt when nothing is queued.
  absl::StatusOr<std::optional<Lease>> LeaseNext(const std::string& worker,
                                                 const LeasePolicy& policy);
  // Renews the lease and records progress. kAccepted: keep running.
  absl::StatusOr<Outcome> Heartbeat(int64_t job_id, const std::string& token, double progress,
                                    const LeasePolicy& policy);
  // Stores the result once: only the attempt holding the lease may, and only once.
  absl::StatusOr<Outcome> ReportDone(int64_t job_id, const std::string& token,
                                     const ResultRow& result);
  // The job ran and failed (bad physics, a cap): failed with the reason, no retry.
  absl::StatusOr<Outcome> ReportFailed(int64_t job_id, const std::string& token,
                                       const std::string& reason);
  // A worker gives a job back unfinished (shutting down): queued again.
  absl::StatusOr<Outcome> ReturnLease(int64_t job_id, const std::string& token);
  // Re-queues (or fails, past max_attempts) every leased job whose deadline passed.
  absl::StatusOr<int> ExpireLeases(const LeasePolicy& policy);

  // Queued and leased jobs become cancelled; NotFound for an unknown id.
  absl::Status CancelSweep(int64_t sweep_id);

  absl::StatusOr<SweepSummary> GetSweep(int64_t sweep_id);
  absl::StatusOr<std::vector<SweepSummary>> ListSweeps();
  absl::StatusOr<std::vector<ExtractionRow>> Extraction(int64_t sweep_id);
  absl::StatusOr<std::vector<BiasRow>> Bias(int64_t sweep_id);
  // v_delimitation: cutter groups with a recorded delimitation only.
  absl::StatusOr<std::vector<DelimitationPoolRow>> Delimitation(int64_t sweep_id);
  absl::StatusOr<std::vector<JobRow>> Jobs(int64_t sweep_id);

  // The loop (loop_store.cpp). A set is stored whole in one transaction or not at all;
  // AlreadyExists for a name taken, InvalidArgument naming the row for a duplicate
  // scenario + condition + observable.
  absl::Status ImportMeasurements(const MeasurementSet& set);
  absl::StatusOr<std::vector<MeasurementSet>> ListMeasurementSets();  // without their rows
  absl::StatusOr<MeasurementSet> GetMeasurementSet(const std::string& name);
  // AlreadyExists for a name taken; NotFound for a parent that is not a version.
  absl::Status SaveModelVersion(const ModelVersion& version);
  absl::StatusOr<std::vector<ModelVersion>> ListModelVersions();  // oldest first
  absl::StatusOr<ModelVersion> GetModelVersion(const std::string& name);
  absl::StatusOr<int64_t> RecordComparison(const Comparison& comparison);
  absl::StatusOr<Comparison> GetComparison(int64_t id);
  // v_comparisons, oldest model version first; `measurement_set` empty: every set.
  absl::StatusOr<std::vector<ComparisonSummary>> ListComparisons(
      const std::string& measurement_set);

 private:
  ResultsDb(sqlite3* handle, Clock clock) : db_(handle), clock_(std::move(clock)) {}
  absl::Status Migrate();
  absl::StatusOr<int> ExpireLocked(const LeasePolicy& policy);
  // The worker calls, under the lock; their wrappers note a full database (NotingFull).
  absl::StatusOr<std::optional<Lease>> LeaseNextLocked(const std::string& worker,
                                                       const LeasePolicy& policy);
  absl::StatusOr<Outcome> HeartbeatLocked(int64_t job_id, const std::string& token,
                                          double progress, const LeasePolicy& policy);
  absl::StatusOr<Outcome> ReportDoneLocked(int64_t job_id, const std::string& token,
                                           const ResultRow& result);
  absl::StatusOr<Outcome> ReportFailedLocked(int64_t job_id, const std::string& token,
                                             const std::string& reason);
  absl::StatusOr<Outcome> ReturnLeaseLocked(int64_t job_id, const std::string& token);
  // Passes `result` on, noting when it says the database is full (ResourceExhausted).
  template <class T>
  T NotingFull(T result) {
    if (!result.ok() && result.status().code() == absl::StatusCode::kResourceExhausted) {
      last_full_at_ = clock_();
    }
    return result;
  }
  absl::StatusOr<Outcome> CheckLease(int64_t job_id, const std::string& token);
  absl::StatusOr<SweepSummary> SummaryLocked(int64_t sweep_id);
  absl::Status SweepExists(int64_t sweep_id);
  // Copies the result of done job `source` to every queued job with its key.
  absl::Status CopyToTwins(int64_t source, const std::string& job_key);

  sqlite3* db_;
  Clock clock_;
  std::string reuse_kernel_;
  double last_full_at_ = -1e300;  // when a write last found the database full
  std::mutex mutex_;  // one connection, one caller at a time
};

}  // namespace crosscut::db
