#pragma once
// Where proto types meet the plan, the database and the scenarios: the only place that
// fills or reads crosscut.v1 messages field by field (the server's handlers and the
// worker's job runner call these; they stay thin).
#include <optional>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "crosscut.pb.h"
#include "db/results_db.h"
#include "dem/scenarios/catalog.h"
#include "server/sweep_spec.h"

namespace crosscut {

// Server: a submitted sweep's plan into the database's rows, and the answer.
v1::JobSpec ToJobSpec(const PlannedJob& job);
db::NewSweep ToNewSweep(const SweepPlan& plan, const std::string& spec_yaml);
void ToSubmitSweepResponse(int64_t sweep_id, const db::NewSweep& sweep,
                           v1::SubmitSweepResponse* response);

// Server: a worker's result into the database. Refuses a result with negative masses or
// counts, naming the field.
absl::StatusOr<db::ResultRow> ToResultRow(const v1::JobResult& result);
v1::JobResult ToJobResult(const db::ResultRow& row);
void ToSweepStatus(const db::SweepSummary& summary, v1::SweepStatus* status);
void ToSweepList(const std::vector<db::SweepSummary>& summaries, v1::ListSweepsResponse* list);
v1::JobState ToJobState(const std::string& state);

// Server: the database's tables into the answers of the Sweeps service.
void ToExtractionTable(const std::vector<db::ExtractionRow>& rows, v1::ExtractionTable* table);
void ToDelimitationTable(const std::vector<db::DelimitationPoolRow>& rows,
                         v1::DelimitationTable* table);
void ToBiasTable(const std::vector<db::BiasRow>& rows, v1::BiasTable* table);
void ToJobList(const std::vector<db::JobRow>& rows, v1::JobList* list);

// Server: the answers of the Workers service. No lease: granted = false.
void ToLeaseResponse(const std::optional<db::Lease>& lease, double lease_seconds,
                     v1::LeaseResponse* response);
void ToHeartbeatResponse(db::Outcome outcome, v1::HeartbeatResponse* response);
void ToReportResponse(db::Outcome outcome, v1::ReportResponse* response);
void ToReturnResponse(db::Outcome outcome, v1::ReturnResponse* response);

// Worker: a leased job's spec into a scenario run, and the run's outcome into a result.
absl::StatusOr<dem::scenario::ScenarioRun> ToScenarioRun(const v1::JobSpec& spec, int threads);
v1::JobResult ToJobResult(const dem::scenario::ScenarioOutcome& outcome,
                          const std::string& kernel_version);
// Client: a job's result as the scenario's outcome, delimitation included: for the
// observables a measurement names (dem/scenarios/measurable.h) and the pooled Eq. 1
// without the FSE (client/fse_free_cells.h).
dem::scenario::ScenarioOutcome ToScenarioOutcome(const v1::JobResult& result);
// Worker: the report of a finished job, its result or its failure.
v1::ReportRequest ToReportRequest(int64_t job_id, const std::string& attempt_token,
                                  const absl::StatusOr<v1::JobResult>& result);

}  // namespace crosscut
