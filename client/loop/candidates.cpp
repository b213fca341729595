#include "client/loop/candidates.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>

#include "absl/strings/str_format.h"

namespace crosscut {
namespace {

using dem::EffectEntry;
using dem::EffectUse;
using dem::ParamSpec;
using dem::Slot;

// The knob of an added effect: its first diagnosable parameter that declares a role (the
// quantity calibration knows it by), else its first diagnosable one; -1 when none.
int StrengthParameter(const dem::EffectInfo& info) {
  int first = -1;
  for (size_t k = 0; k < info.params.size(); ++k) {
    if (!info.params[k].diagnose) continue;
    if (!info.params[k].role.empty()) return static_cast<int>(k);
    if (first < 0) first = static_cast<int>(k);
  }
  return first;
}

bool ModelHas(const dem::ModelSpec& model, const std::string& effect) {
  for (const EffectUse* use : model.Effects())
    if (use->info().name == effect) return true;
  return false;
}

// May `entry` be added to `model`: a single slot (normal, tangential, rolling) only when
// empty; adhesion and body effects beside those already there, but not twice.
bool SlotOpen(const dem::ModelSpec& model, const EffectEntry& entry) {
  switch (entry.info.slot) {
    case Slot::kNormal: return !model.normal;
    case Slot::kTangential: return !model.tangential;
    case Slot::kRolling: return !model.rolling;
    case Slot::kAdhesion:
    case Slot::kBody: return !ModelHas(model, entry.info.name);
  }
  return false;
}

bool LogScale(const dem::Span& span) { return span.lo > 0.0 && span.hi >= 10.0 * span.lo; }

double GivenOrDefault(const EffectUse& use, int k) {
  const auto it = use.given.find(k);
  return it != use.given.end() ? it->second : use.info().params[k].default_value;
}

std::vector<std::string> Names(const std::vector<Candidate>& candidates) {
  std::vector<std::string> names;
  for (const Candidate& c : candidates) names.push_back(c.name);
  return names;
}

absl::Status CheckNames(const std::vector<std::string>& asked, const std::vector<Candidate>& all,
                        const std::string& option) {
  const std::vector<std::string> known = Names(all);
  for (const std::string& name : asked) {
    if (std::find(known.begin(), known.end(), name) != known.end()) continue;
    const std::string closest = dem::ClosestName(name, known);
    return absl::InvalidArgumentError(absl::StrFormat(
        "%s: %s must be a candidate of this model: %s%s", option, name, dem::JoinNames(known),
        closest.empty() ? "" : "; did you mean '" + closest + "'?"));
  }
  return absl::OkStatus();
}

}  // namespace

std::vector<Candidate> ListCandidates(const dem::ModelSpec& model) {
  std::vector<Candidate> out;
  for (const EffectEntry& entry : dem::EffectCatalogue()) {
    if (!SlotOpen(model, entry)) continue;
    const int k = StrengthParameter(entry.info);
    if (k < 0) continue;  // nothing to move: not a diagnosis candidate
    // Added with its knob set and every other parameter at its default: an effect with
    // another required parameter cannot be.
    bool addable = true;
    for (size_t j = 0; j < entry.info.params.size(); ++j)
      if (entry.info.params[j].required && static_cast<int>(j) != k) addable = false;
    if (!addable) continue;
    const ParamSpec& p = entry.info.params[k];
    out.push_back({.name = entry.info.name,
                   .kind = CandidateKind::kAddedEffect,
                   .slot = entry.info.slot,
                   .effect = entry.info.name,
                   .parameter = p.name,
                   .unit = p.unit,
                   .span = *p.diagnose,
                   .base_value = 0.0,
                   .log_scale = LogScale(*p.diagnose),
                   .summary = entry.info.summary});
  }
  for (const EffectUse* use : model.Effects()) {
    for (size_t k = 0; k < use->info().params.size(); ++k) {
      const ParamSpec& p = use->info().params[k];
      // A role-bearing parameter is calibrated: it is re-tuned with every candidate.
      if (!p.diagnose || !p.role.empty()) continue;
      out.push_back({.name = use->info().name + "." + p.name,
                     .kind = CandidateKind::kFreedParameter,
                     .slot = use->info().slot,
                     .effect = use->info().name,
                     .parameter = p.name,
                     .unit = p.unit,
                     .span = *p.diagnose,
                     .base_value = GivenOrDefault(*use, static_cast<int>(k)),
                     .log_scale = LogScale(*p.diagnose),
                     .summary = p.description});
    }
  }
  return out;
}

absl::StatusOr<std::vector<Candidate>> SelectCandidates(const std::vector<Candidate>& all,
                                                        const std::vector<std::string>& only,
                                                        const std::vector<std::string>& exclude) {
  if (absl::Status s = CheckNames(only, all, "--candidates"); !s.ok()) return s;
  if (absl::Status s = CheckNames(exclude, all, "--exclude"); !s.ok()) return s;
  std::vector<Candidate> out;
  for (const Candidate& c : all) {
    if (!only.empty() && std::find(only.begin(), only.end(), c.name) == only.end()) continue;
    if (std::find(exclude.begin(), exclude.end(), c.name) != exclude.end()) continue;
    out.push_back(c);
  }
  return out;
}

std::vector<RetuneKnob> RetuneKnobs(const dem::ModelSpec& model) {
  // A role two effects declare (adhesion_constant.f and adhesion_wall.f) cannot be set by
  // its scenario parameter: it is not re-tuned.
  std::map<std::string, int> declared;
  for (const EffectUse* use : model.Effects())
    for (const ParamSpec& p : use->info().params)
      if (!p.role.empty()) ++declared[p.role];
  std::vector<RetuneKnob> out;
  for (const EffectUse* use : model.Effects()) {
    for (size_t k = 0; k < use->info().params.size(); ++k) {
      const ParamSpec& p = use->info().params[k];
      if (p.role.empty() || declared[p.role] != 1) continue;
      const dem::Span limits = p.diagnose ? *p.diagnose : dem::Span{p.min, p.max};
      out.push_back({.role = p.role,
                     .effect = use->info().name,
                     .parameter = p.name,
                     .value = GivenOrDefault(*use, static_cast<int>(k)),
                     .step = 0.1 * (limits.hi - limits.lo),
                     .limits = limits});
    }
  }
  return out;
}

absl::StatusOr<std::string> ModelWithCandidate(const dem::ModelSpec& model,
                                               const Candidate& candidate, double strength) {
  dem::ModelSpec out = model;
  if (candidate.kind == CandidateKind::kFreedParameter) {
    absl::StatusOr<std::pair<EffectUse*, int>> found =
        dem::FindModelParam(out, candidate.effect + "." + candidate.parameter);
    if (!found.ok()) return found.status();
    found->first->given[found->second] = strength;
    return dem::WithEveryParameter(out).ToString();
  }
  const EffectEntry* entry = dem::FindEffect(candidate.effect);
  if (entry == nullptr) return absl::NotFoundError("no effect " + candidate.effect);
  EffectUse use{entry, {}};
  use.given[entry->info.ParamIndex(candidate.parameter)] = strength;
  switch (entry->info.slot) {
    case Slot::kNormal: out.normal = use; break;
    case Slot::kTangential: out.tangential = use; break;
    case Slot::kRolling: out.rolling = use; break;
    case Slot::kAdhesion: out.adhesion.push_back(use); break;
    case Slot::kBody: out.body.push_back(use); break;
  }
  const std::string text = dem::WithEveryParameter(out).ToString();
  // The round trip is the spec's own check (a required parameter left unset, ...).
  if (absl::StatusOr<dem::ModelSpec> parsed = dem::ParseModelSpec(text); !parsed.ok())
    return parsed.status();
  return text;
}

absl::StatusOr<std::string> ModelAtPoint(const dem::ModelSpec& model, const Candidate* candidate,
                                         double strength, const std::vector<RetuneKnob>& knobs,
                                         const std::vector<double>& retune) {
  dem::ModelSpec moved = model;
  for (size_t j = 0; j < knobs.size() && j < retune.size(); ++j) {
    absl::StatusOr<std::pair<EffectUse*, int>> found =
        dem::FindModelParam(moved, knobs[j].effect + "." + knobs[j].parameter);
    if (!found.ok()) return found.status();
    found->first->given[found->second] = retune[j];
  }
  if (candidate == nullptr) return dem::WithEveryParameter(moved).ToString();
  return ModelWithCandidate(moved, *candidate, strength);
}

double KnobCoordinate(const Candidate& c, double strength) {
  const double t = c.log_scale ? std::log(strength / c.span.lo) / std::log(c.span.hi / c.span.lo)
                               : (strength - c.span.lo) / (c.span.hi - c.span.lo);
  return 2.0 * t - 1.0;
}

double KnobStrength(const Candidate& c, double coordinate) {
  const double t = 0.5 * (coordinate + 1.0);
  return c.log_scale ? c.span.lo * std::pow(c.span.hi / c.span.lo, t)
                     : c.span.lo + t * (c.span.hi - c.span.lo);
}

std::vector<double> StrengthLevels(const Candidate& candidate) {
  const double lo = candidate.span.lo, hi = candidate.span.hi;
  const double mid = candidate.log_scale ? std::sqrt(lo * hi) : 0.5 * (lo + hi);
  return {lo, mid, hi};
}

}  // namespace crosscut
