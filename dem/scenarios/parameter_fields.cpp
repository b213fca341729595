#include "dem/scenarios/parameter_fields.h"

namespace dem::scenario::fields {

// The ore and model parameters every particle scenario takes. The three calibrated
// parameters default to "as in the model spec" (the paper's Solution 2).
const std::vector<OreField>& OreFields() {
  static const std::vector<OreField> fields = {
      {"rolling_friction", "-", "rolling.mu_r (unset: the model's; paper: 0.69)", nullptr,
       &OreModel::rolling_friction},
      {"sliding_friction", "-", "tangential.mu_s (unset: the model's; paper: 0.90)", nullptr,
       &OreModel::sliding_friction},
      {"attractive_force", "-",
       "adhesion f, weights of the lighter particle (unset: the model's; paper: 0.58)", nullptr,
       &OreModel::attractive_force},
      {"density_kg_m3", "kg/m^3", "particle density", &OreModel::density},
      {"particle_youngs_pa", "Pa", "particle Young's modulus", &OreModel::particle_youngs},
      {"wall_youngs_pa", "Pa", "wall Young's modulus", &OreModel::wall_youngs},
      {"belt_friction", "-", "particle-belt sliding friction", &OreModel::belt_friction, nullptr,
       "cutter"},
      {"wall_friction", "-", "particle-steel sliding friction", &OreModel::wall_friction},
      {"steps_per_stage", "-", "time steps per resolved contact stage, dt = t_resolved / N",
       &OreModel::steps_per_stage},
  };
  return fields;
}

std::vector<std::string> Names(const std::vector<ScenarioParameter>& parameters) {
  std::vector<std::string> names;
  for (const ScenarioParameter& p : parameters) names.push_back(p.name);
  return names;
}

void BindOre(const ScenarioRun& run, OreModel* ore) {
  if (run.ore) ApplyOre(*run.ore, ore, false);
  if (!run.model_spec.empty()) ore->model_spec = run.model_spec;
}

}  // namespace dem::scenario::fields
