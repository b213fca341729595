#pragma once
// What a diagnosis may add to a model: every catalogued effect the model lacks, in the
// slot it would fill, and every parameter the model holds fixed, each with the one knob
// (its strength) the diagnosis moves over the span its registration declares. Read off
// the catalogue, so an effect a user registers with a diagnose span becomes a candidate
// with no other change. Also the model's calibrated quantities a candidate may trade off
// with (the parameters that declare a role), which the diagnosis re-tunes beside it.
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "dem/model_spec.h"

namespace crosscut {

enum class CandidateKind {
  kAddedEffect,    // an effect the model lacks, added at its strength
  kFreedParameter  // a parameter of one of the model's effects, moved from its value
};

struct Candidate {
  std::string name;  // the effect's name, or "effect.parameter" for a freed parameter
  CandidateKind kind = CandidateKind::kAddedEffect;
  dem::Slot slot = dem::Slot::kAdhesion;
  std::string effect, parameter, unit;  // the knob: which effect's which parameter
  dem::Span span;                       // the registration's diagnose span
  // A freed parameter's value in the model (the nested null: strength = base_value);
  // an added effect's null is the model without it.
  double base_value = 0.0;
  // Levels spread on a log scale (a span over a decade or more that starts above 0).
  bool log_scale = false;
  std::string summary;  // the effect's law, one line
};

// A calibrated quantity of the model the diagnosis re-tunes: a parameter declaring a role
// (rolling_friction, ...), moved by `step` around `value` inside `limits`.
struct RetuneKnob {
  std::string role;
  std::string effect, parameter;
  double value = 0.0, step = 0.0;
  dem::Span limits;  // the diagnose span, else the parameter's range
};

// Every candidate of `model`, added effects in catalogue order first, then freed
// parameters in the model's slot order.
std::vector<Candidate> ListCandidates(const dem::ModelSpec& model);

// The candidates named in `only` (all when empty) less those in `exclude`. An unknown
// name in either is refused with the known ones and a did-you-mean.
absl::StatusOr<std::vector<Candidate>> SelectCandidates(const std::vector<Candidate>& all,
                                                        const std::vector<std::string>& only,
                                                        const std::vector<std::string>& exclude);

// The model's role-bearing parameters, in slot order; `step` is a tenth of each one's span.
std::vector<RetuneKnob> RetuneKnobs(const dem::ModelSpec& model);

// The model with the candidate at `strength` (an added effect with its knob set, or the
// freed parameter moved), as a spec every parameter of which is written out.
absl::StatusOr<std::string> ModelWithCandidate(const dem::ModelSpec& model,
                                               const Candidate& candidate, double strength);

// The model at one design point: the candidate (when given) at `strength`, each knob at
// its value in `retune` (RetuneKnobs order); every parameter written out.
absl::StatusOr<std::string> ModelAtPoint(const dem::ModelSpec& model, const Candidate* candidate,
                                         double strength, const std::vector<RetuneKnob>& knobs,
                                         const std::vector<double>& retune);

// The knob's coordinate on [-1, 1] across its span (log spaced where its levels are), and
// back: the axis on which signatures are fitted and strengths refined.
double KnobCoordinate(const Candidate& candidate, double strength);
double KnobStrength(const Candidate& candidate, double coordinate);

// Three design levels of the knob across its span: lo, the middle (geometric on a log
// scale) and hi.
std::vector<double> StrengthLevels(const Candidate& candidate);

}  // namespace crosscut
