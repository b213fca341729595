#pragma once
// The simulations behind a diagnosis: every candidate's design points (diagnosis.h) at
// every measured condition, as one sweep whose list points name their model, and the
// signatures read back from its jobs. The rows are the measured ones and then every other
// observable the scenarios report at the measured conditions: where a next measurement
// could be. A design point the server has run before (the model as it is: compare's own
// runs) is reused through its job key, so a second diagnosis at the same conditions runs
// nothing.
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "client/loop/diagnosis.h"
#include "crosscut.pb.h"
#include "dem/scenarios/measurable.h"

namespace crosscut {

struct SignatureRow {
  std::string scenario;
  dem::scenario::Condition condition;
  std::string observable, unit;
  int measured = -1;  // index into the measurement rows; -1: not measured
  std::string Label() const;  // "lifting_cylinder.repose_angle_deg at fill_fraction=0.5"
};

// The measured rows in their order, then the unmeasured observables of each measured
// condition (scenario order, observable order).
absl::StatusOr<std::vector<SignatureRow>> SignatureRows(
    const std::vector<dem::scenario::Measurement>& rows, const dem::scenario::Ore& ore);

// Every design point of every candidate, as a model spec: [signature][point].
absl::StatusOr<std::vector<std::vector<std::string>>> DesignModels(
    const dem::ModelSpec& model, const std::string& model_as_stored,
    const std::vector<Candidate>& candidates, const std::vector<RetuneKnob>& knobs);

// The sweeps running each distinct design model at each measured condition, `replicates`
// times with paired seeds 1..R (compare's, so the model as it is reuses compare's runs):
// one sweep, or as many as keep each within `max_jobs` (a server's cap per sweep), the
// models split between them in order and none split across two.
std::vector<std::string> SignatureSpecYamls(const std::vector<SignatureRow>& rows,
                                            const std::vector<std::vector<std::string>>& models,
                                            const std::string& name, const std::string& scale,
                                            int replicates, int64_t max_jobs);

// Runs of one model at the given rows' conditions, as a sweep (paired seeds 1..R); one
// list point per distinct (model, condition).
std::string ModelsAtRowsYaml(const std::vector<SignatureRow>& rows,
                             const std::vector<std::string>& models, const std::string& name,
                             const std::string& scale, int replicates);

// Per row, the mean over the done runs of `model` at the row's condition (NaN: none).
std::vector<double> MeansAt(const std::vector<SignatureRow>& rows, const std::string& model,
                            const v1::JobList& jobs);

// The signatures from the sweep's jobs: per point and row, the mean over the replicates
// and its SE (NaN below two values). Refused when a design point has no done job at a
// condition.
absl::StatusOr<std::vector<Signature>> CollectSignatures(
    const std::vector<SignatureRow>& rows, const std::vector<Candidate>& candidates,
    const std::vector<RetuneKnob>& knobs, const std::vector<std::vector<std::string>>& models,
    const v1::JobList& jobs);

}  // namespace crosscut
