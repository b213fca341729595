#pragma once
// What the model-vs-measurement loop keeps in the results database: measurement sets,
// model versions and comparisons. Plain rows: the client checks the names against the
// scenarios before they get here; the database only keeps them whole and unique.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace crosscut::db {

struct MeasurementRow {
  int64_t line = 0;  // in the imported file
  std::string scenario, condition, observable;
  double value = 0.0, sd = 0.0;
  int64_t repeats = 1;
  std::string unit, source;
};

struct MeasurementSet {
  std::string name, source_file, imported_at;
  std::vector<MeasurementRow> rows;
};

struct ModelVersion {
  std::string name, spec;
  std::optional<std::string> parent;
  std::string note, created_at;
};

struct ComparisonRow {
  std::string scenario, condition, observable;
  double measured = 0.0, sd = 0.0;
  int64_t repeats = 1;
  double u = 0.0;  // sd / sqrt(repeats), what z weighs the difference by
  std::optional<double> predicted, se, z;
  int64_t n = 0;
};

struct Comparison {
  int64_t id = 0;
  std::string model, measurement_set, scale, kernel_version;
  int64_t replicates = 0;
  std::optional<int64_t> sweep_id;
  double chi2 = 0.0;
  int64_t dof = 0;
  std::string created_at;
  std::vector<ComparisonRow> rows;  // empty in lists
};

// A row of v_comparisons.
struct ComparisonSummary {
  int64_t id = 0;
  std::string model;
  std::optional<std::string> parent;
  std::string model_created_at, measurement_set, scale, kernel_version;
  double chi2 = 0.0;
  int64_t dof = 0;
  std::string created_at;
};

}  // namespace crosscut::db
