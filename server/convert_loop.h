#pragma once
// The loop's proto messages against the scenarios' measurements and the database's rows:
// the only place that fills or reads the Loop service's messages field by field.
#include "absl/status/statusor.h"
#include "crosscut.pb.h"
#include "db/loop_records.h"
#include "dem/scenarios/measurable.h"

namespace crosscut {

// A set's or a version's name: 1 to 100 letters, digits, '_', '.' or '-'.
bool IsPlainName(const std::string& name);

// Client: a measurement read from a file into its message, and back.
v1::Measurement ToMeasurementProto(const dem::scenario::Measurement& m);
dem::scenario::Measurement FromMeasurementProto(const v1::Measurement& m);

// Server: a set to import, each row checked (CheckMeasurement, the paper's ore), into the
// database's rows. Errors name the row: `lab.csv:7: sd=0 must be ...` (`measurements[6]`
// when the row has no line).
absl::StatusOr<db::MeasurementSet> ToMeasurementSetRow(const v1::MeasurementSet& set);
void ToMeasurementSetProto(const db::MeasurementSet& set, bool with_rows,
                           v1::MeasurementSet* out);

void ToModelVersionProto(const db::ModelVersion& version, v1::ModelVersion* out);

// Server: a comparison to record (checked: finite chi2, dof >= 0, rows named).
absl::StatusOr<db::Comparison> ToComparisonRow(const v1::Comparison& comparison);
void ToComparisonProto(const db::Comparison& comparison, v1::Comparison* out);
void ToComparisonProto(const db::ComparisonSummary& summary, v1::Comparison* out);

}  // namespace crosscut
