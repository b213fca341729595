#pragma once
// Which effect the model lacks, from simulations already run: each candidate's signature
// (a small design in its strength and the re-tuned quantities, at the measured conditions)
// becomes a surrogate per measured row; the candidate's best fit to the measurements, its
// chi^2 drop against the nested model with only the re-tuned quantities, the likelihood
// ratio and F tests, the verdict, the candidates the data cannot tell apart and the
// measurement that would. Pure functions of numbers: the command runs the sweeps.
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "client/loop/candidates.h"

namespace crosscut {

// One row as the diagnosis sees it: the measured value and its uncertainty u, and a label
// for the sentences ("lifting_cylinder.repose_angle_deg at fill_fraction=0.5"). A row not
// measured (an observable the runs report at a measured condition) counts in no chi^2; it
// is where the next measurement may be, with u the noise one measurement of it would have.
struct DiagnosedRow {
  std::string label;
  double measured = 0.0, u = 0.0;
  bool is_measured = true;
};

// One simulated design point: the candidate's strength (nullopt: the candidate absent,
// the model as it is) and each re-tuned quantity's value (RetuneKnob order); per row, the
// mean over the paired replicates and its SE (NaN when the runs gave no value).
struct SignaturePoint {
  std::optional<double> strength;
  std::vector<double> retune;
  std::vector<double> mean, se;
};

struct Signature {
  Candidate candidate;
  std::vector<RetuneKnob> knobs;
  std::vector<SignaturePoint> points;
};

// The design of a signature: the model as it is at the knobs' values and one step either
// side of each (these points are the same for every candidate: the server runs them once),
// then the candidate at its three StrengthLevels and, at the middle one, a step either
// side of each knob.
std::vector<SignaturePoint> SignatureDesign(const Candidate& candidate,
                                            const std::vector<RetuneKnob>& knobs);

enum class Verdict { kEffect, kNoneNeeded, kUnexplained };
const char* VerdictName(Verdict verdict);  // effect, none_needed, unexplained

struct CandidateFit {
  std::string name;
  double strength = 0.0, strength_se = 0.0;  // the knob, in its unit
  std::vector<double> retune;                // the re-tuned quantities at the best fit
  double chi2 = 0.0;
  int64_t dof = 0;
  double chi2_drop = 0.0;   // against the nested model (re-tuned quantities only)
  double lr_p = 1.0;        // P(chi^2_1 > drop)
  double f_p = 1.0;         // P(F(1, dof) > drop / (chi2 / dof)); 1 when dof = 0
  double fit_p = 1.0;       // P(chi^2_dof > chi2): is what is left noise?
  bool significant = false;
  // The surrogate's figures, or (verified) those of runs at the best fit.
  bool verified = false;
  std::vector<double> predicted;  // per row, at the best fit
  std::string explains;           // in words: the rows it moves towards the measurement
  std::vector<std::string> confused_with;
};

struct Diagnosis {
  int64_t rows = 0;
  double chi2_before = 0.0;  // the model as it is
  int64_t dof_before = 0;
  double chi2_nested = 0.0;  // the model with its calibrated quantities re-tuned
  int64_t dof_nested = 0;
  std::vector<double> nested_retune;
  double alpha = 0.0;  // the per-candidate significance level (Bonferroni)
  Verdict verdict = Verdict::kNoneNeeded;
  std::vector<CandidateFit> candidates;  // best (lowest chi^2) first
  std::string pattern;           // unexplained: the residual pattern, in words
  std::string next_measurement;  // the row that best separates confused candidates
  // What a re-assessment needs: each row's combined uncertainty, and the predictions of
  // the model as it is and of the nested model.
  std::vector<double> sigma, as_is_prediction, nested_prediction;
};

struct DiagnosisOptions {
  double family_alpha = 0.01;    // shared over the candidates (Bonferroni)
  double noise_level = 0.05;     // chi^2 above its 95 % point is beyond noise
  double explained_level = 1e-3;  // what is left after the fit must not be beyond this
};

// `signatures[k].points` carry the design SignatureDesign gave, filled with the runs'
// means and SEs for every row. Refused when a signature's points do not cover its design
// or a row has no value at some point.
absl::StatusOr<Diagnosis> Diagnose(const std::vector<DiagnosedRow>& rows,
                                   const std::vector<Signature>& signatures,
                                   const DiagnosisOptions& options = {});

// How many of the leading fits the command verifies by simulation.
inline constexpr int kVerifiedCandidates = 3;

// The runs at a fit's best point replace its surrogate figures: `simulated[name]` holds one
// value per row (the replicates' mean). Every figure of those fits is computed again from
// the runs, and the ranking and the verdict with them.
absl::Status Reassess(Diagnosis& d, const std::vector<DiagnosedRow>& rows,
                      const std::map<std::string, std::vector<double>>& simulated,
                      const DiagnosisOptions& options = {});

}  // namespace crosscut
