#pragma once
// The model-vs-measurement loop's report pages (docs/report.md): one comparison (measured
// against predicted per observable, each row's z), and the history (chi^2/dof per model
// version: the error falling). Pure: protos in, a page out.
#include <string>
#include <vector>

#include "crosscut.pb.h"

namespace crosscut::report {

std::string ComparisonHtml(const v1::Comparison& comparison, const std::string& generated_at);

// `comparisons` as the server lists them (oldest model version first), `set` the
// measurement set they were narrowed to ("" for every set).
std::string HistoryHtml(const v1::ComparisonList& comparisons, const std::string& set,
                        const std::string& generated_at);

// What diagnose found, in words and figures, for its page (the diagnosis itself is not
// stored: diagnose --report writes the page from its result).
struct CandidateSummary {
  std::string name, strength;  // strength: "k = 0.495 +/- 0.009 s/m"
  double chi2_per_dof_after = 0.0, p_lr = 1.0, p_f = 1.0;
  bool significant = false, verified = false;
  std::string explains;
};

struct DiagnosisSummary {
  std::string model, measurements, scale, kernel_version;
  int replicates = 0;
  int64_t rows = 0;
  double chi2_per_dof_before = 0.0;
  std::vector<CandidateSummary> candidates;  // best first
  std::string verdict;                       // "effect: rolling_viscous (k = ...)"
  std::string next_measurement;
};

// fig-candidates: each candidate's chi^2/dof after its fit against the model's before.
std::string DiagnosisHtml(const DiagnosisSummary& diagnosis, const std::string& generated_at);

}  // namespace crosscut::report
