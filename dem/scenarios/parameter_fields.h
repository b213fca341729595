#pragma once
// Scenario parameters bound by name to the fields of a scenario's parameter struct, and the
// ore and model parameters every particle scenario takes: the one binding the catalogue's
// scenarios (catalog.cpp, sphere_tests.cpp) share. Internal to dem/scenarios.
#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/strings/str_format.h"
#include "dem/model_spec.h"
#include "dem/scenarios/catalog.h"
#include "dem/scenarios/common.h"

namespace dem::scenario::fields {

// A named parameter bound to a field of the scenario's parameter struct.
template <typename Params>
struct Field {
  const char* name;
  const char* unit;
  const char* help;
  double Params::*member;
  const char* only_for = nullptr;  // the one scenario it applies to (an apparatus); null: all
};

// Whether a field applies to `scenario`.
inline bool AppliesTo(const char* only_for, const std::string& scenario) {
  return only_for == nullptr || scenario == only_for;
}

// An ore or model parameter: a plain value, or a shortcut into the model spec that is
// unset (the spec's own value) until a job gives it.
struct OreField {
  const char* name;
  const char* unit;
  const char* help;
  double OreModel::*member = nullptr;
  std::optional<double> OreModel::*shortcut = nullptr;
  const char* only_for = nullptr;  // belt_friction: the cutter's belt only
};

// The ore and model parameters every particle scenario takes (the three calibrated ones
// default to "as in the model spec").
const std::vector<OreField>& OreFields();

// The names of `parameters`, in order.
std::vector<std::string> Names(const std::vector<ScenarioParameter>& parameters);

// The job's ore and model before its named parameters, which may override the density.
// An explicit model spec wins over the ore's.
void BindOre(const ScenarioRun& run, OreModel* ore);

// `fields` and the ore fields that apply to `scenario`, with their defaults (the ore's
// those of `ore`: the scenario's own, as the stream scenarios' steps per stage).
template <typename Params>
std::vector<ScenarioParameter> Describe(const std::vector<Field<Params>>& fields,
                                        const std::string& scenario, const OreModel& ore = {}) {
  const Params defaults;
  std::vector<ScenarioParameter> out;
  for (const Field<Params>& f : fields) {
    if (AppliesTo(f.only_for, scenario))
      out.push_back({f.name, f.unit, defaults.*(f.member), f.help});
  }
  for (const OreField& f : OreFields()) {
    if (!AppliesTo(f.only_for, scenario)) continue;
    out.push_back({f.name, f.unit,
                   f.member ? std::optional<double>(ore.*(f.member)) : ore.*(f.shortcut), f.help});
  }
  return out;
}

// Sets each named parameter on `params` (and its ore); unknown names are refused.
template <typename Params>
absl::Status Apply(const ScenarioRun& run, const std::vector<Field<Params>>& fields, Params& params,
                   OreModel* ore) {
  for (const auto& [name, value] : run.parameters) {
    if (!std::isfinite(value)) {
      return absl::InvalidArgumentError(absl::StrFormat(
          "%s: parameter %s=%g must be a finite number", run.scenario, name, value));
    }
    bool found = false;
    const char* owner = nullptr;  // the scenario a field of another apparatus belongs to
    for (const Field<Params>& f : fields) {
      if (name != f.name) continue;
      if (!AppliesTo(f.only_for, run.scenario)) {
        owner = f.only_for;
        continue;
      }
      params.*(f.member) = value;
      found = true;
    }
    for (const OreField& f : OreFields()) {
      if (name != f.name) continue;
      if (!AppliesTo(f.only_for, run.scenario)) {
        owner = f.only_for;
        continue;
      }
      if (f.member) ore->*(f.member) = value;
      else ore->*(f.shortcut) = value;
      found = true;
    }
    if (!found && owner != nullptr) {
      return absl::InvalidArgumentError(absl::StrFormat(
          "%s: parameter %s belongs to %s, not to %s (it has no effect here)", run.scenario, name,
          owner, run.scenario));
    }
    if (!found) {
      const std::vector<std::string> known = Names(*ScenarioParameters(run.scenario));
      const std::string closest = ClosestName(name, known);
      return absl::InvalidArgumentError(
          absl::StrFormat("%s: unknown parameter '%s'%s (known: %s)", run.scenario, name,
                          closest.empty() ? "" : absl::StrFormat("; did you mean '%s'?", closest),
                          JoinNames(known)));
    }
  }
  return absl::OkStatus();
}
}  // namespace dem::scenario::fields
