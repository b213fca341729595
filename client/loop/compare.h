#pragma once
// The model against a measurement set: the sweep that predicts every measured condition
// (paired seeds), each row's prediction with its replicate SE, z, chi^2, and in words
// where the model fails. Pure functions of the rows and the jobs' results; the command
// (compare_command.cpp) submits, waits and prints.
#include <cstdint>
#include <string>
#include <vector>

#include "crosscut.pb.h"
#include "dem/scenarios/measurable.h"

namespace crosscut {

// Fewer replicates than this give no SE: z then rests on the measurement's uncertainty
// alone, and the output says so.
inline constexpr int kMinReplicatesForSe = 3;

// A sweep spec running `model_spec` at every distinct (scenario, condition) of `rows`,
// `replicates` times with paired seeds from `first_seed`.
std::string PredictionSpecYaml(const std::vector<dem::scenario::Measurement>& rows,
                               const std::string& name, const std::string& model_spec,
                               const std::string& scale, int replicates, int64_t first_seed);

struct RowComparison {
  dem::scenario::Measurement measured;
  double u = 0.0;                // the measured value's standard uncertainty, sd / sqrt(repeats)
  int64_t n = 0;                 // replicates that gave a value
  int64_t runs = 0;              // replicates run at the condition
  double predicted = 0.0, se = 0.0, sd = 0.0;  // NaN when absent or not estimated
  double z = 0.0;                // NaN without a prediction
  bool flag = false;             // |z| > 2
};

struct ObservableSummary {
  std::string scenario, observable, unit;
  int64_t rows = 0;
  double rmse = 0.0, mean_z = 0.0;
};

struct ComparisonReport {
  std::vector<RowComparison> rows;
  double chi2 = 0.0;
  int64_t dof = 0;
  bool se_estimated = true;  // every prediction had kMinReplicatesForSe replicates
  std::string kernel_version;
  std::vector<ObservableSummary> observables;
  double chi2_per_dof() const;
};

// Each row's prediction from the done jobs whose scenario and parameters are its.
ComparisonReport Compare(const std::vector<dem::scenario::Measurement>& rows,
                         const v1::JobList& jobs);

// Where the model fails, in sentences: the rows beyond 2 sigma, largest first, and the
// trends along one parameter that the model gets the wrong way round.
std::vector<std::string> WhereItFails(const ComparisonReport& report, size_t max_rows = 5);

// "the 15 mm group's extraction" for extraction_15mm_pct; "" for a plain name.
std::string DescribeObservable(const std::string& observable);

// A figure in the words and tables: 4 significant digits, "-" for NaN.
std::string FormatFigure(double v);
// " deg", " %"; nothing for a ratio (unit "1") or a dimensionless parameter ("-").
std::string UnitSuffix(const std::string& unit);

}  // namespace crosscut
