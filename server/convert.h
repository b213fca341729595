#pragma once
// Where proto types meet the plan and the database: the server's only translation layer.
#include "crosscut.pb.h"
#include "db/results_db.h"
#include "server/sweep_spec.h"

namespace crosscut {

v1::JobSpec ToJobSpec(const PlannedJob& job);
// Refuses a result with negative masses or counts, naming the field.
absl::StatusOr<db::ResultRow> ToResultRow(const v1::JobResult& result);
v1::JobResult ToJobResult(const db::ResultRow& row);
void ToSweepStatus(const db::SweepSummary& summary, v1::SweepStatus* status);
v1::JobState ToJobState(const std::string& state);

}  // namespace crosscut
