#pragma once
// A model spec is data: which effect fills each slot and the parameters given to it,
// e.g. "normal=hysteretic_linear(restitution=0.3) tangential=coulomb_spring(mu_s=0.9)
// rolling=rolling_epsd(mu_r=0.69) adhesion=adhesion_constant(f=0.58) body=gravity".
// Only explicitly given parameters are kept, so a canonical spec prints back unchanged.
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "absl/status/statusor.h"
#include "dem/effects/effect.h"

namespace dem {

enum class FrictionLoad : uint8_t { kRepulsive, kNet };

struct EffectUse {
  const EffectEntry* entry = nullptr;
  std::map<int, double> given;  // parameter index -> value (choice: index into choices)
  const EffectInfo& info() const { return entry->info; }
};

struct ModelSpec {
  std::optional<EffectUse> normal, tangential, rolling;
  std::vector<EffectUse> adhesion, body;
  FrictionLoad friction_load = FrictionLoad::kRepulsive;

  std::string ToString() const;
  // Every effect of the spec in slot order (normal, tangential, rolling, adhesion..., body...).
  std::vector<const EffectUse*> Effects() const;
  std::vector<EffectUse*> MutableEffects();
};

absl::StatusOr<ModelSpec> ParseModelSpec(std::string_view text);

// The same model with every parameter written out: the default of each one not given,
// except a required one (given already) and one that follows another's value (it stays
// tied to it). Runs as the original does; a saved model version keeps this form, so a
// later change of a default cannot change what the version means.
ModelSpec WithEveryParameter(ModelSpec spec);

// Parses one parameter value: a number in range, or a choice name. `where` prefixes errors.
absl::StatusOr<double> ParseParamValue(const ParamSpec& spec, std::string_view text,
                                       std::string_view where);
absl::Status CheckParamValue(const ParamSpec& spec, double value, std::string_view where);
std::string FormatParamValue(const ParamSpec& spec, double value);

// Finds a parameter by "name" (unique among the spec's effects) or "effect.name".
absl::StatusOr<std::pair<EffectUse*, int>> FindModelParam(ModelSpec& model,
                                                          std::string_view qualified_name);

// Finds the one parameter of the spec's effects that declares `role` (kRollingFriction,
// ...): NotFound when none does, InvalidArgument when two do.
absl::StatusOr<std::pair<EffectUse*, int>> FindModelParamByRole(ModelSpec& model,
                                                                std::string_view role);

// "did you mean" helper: the closest candidate by edit distance, or "".
std::string ClosestName(std::string_view name, const std::vector<std::string>& candidates);
std::string JoinNames(const std::vector<std::string>& names);

}  // namespace dem
