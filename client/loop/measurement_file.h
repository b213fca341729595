#pragma once
// Measurement sets and conditions files as CSV (docs/measurements.md): read and checked
// row by row with the file, the line and the column in every error, and written back.
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "dem/scenarios/measurable.h"

namespace crosscut {

// A measurement set: one measured value a row. Columns scenario, observable, value, sd,
// unit (required), condition, repeats, source (optional). An observable may be written
// with its scenario in front (lifting_cylinder.repose_angle_deg). Refused whole at the
// first bad row: unknown scenario, parameter or observable (did-you-mean), a parameter
// out of range, a missing, zero or negative sd, a unit that is not the observable's, a
// condition + observable given twice.
absl::StatusOr<std::vector<dem::scenario::Measurement>> ReadMeasurementFile(
    const std::string& path);
absl::StatusOr<std::vector<dem::scenario::Measurement>> ParseMeasurements(
    const std::string& text, const std::string& source);

// The CSV of a set, in the columns the reader takes; it reads back to the same rows.
std::string MeasurementCsv(const std::vector<dem::scenario::Measurement>& rows);

// A conditions file: what to simulate and report, for `crosscut synth`. Columns scenario,
// observable (required), condition, unit, source (optional); the same checks as a set's
// but for the numbers it does not have. Rows come back with value, sd = 0.
absl::StatusOr<std::vector<dem::scenario::Measurement>> ReadConditionsFile(const std::string& path);

// Several conditions files read as one set of conditions, in the order given (a
// characterisation set made of the sphere tests' file and a lab test's, say); a condition
// and observable named in two of them is refused with both files and lines.
absl::StatusOr<std::vector<dem::scenario::Measurement>> ReadConditionsFiles(
    const std::vector<std::string>& paths);

}  // namespace crosscut
