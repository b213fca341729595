#include "dem/scenarios/common.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <unordered_map>

#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"

namespace dem::scenario {

std::vector<SizeGroup> PaperSizeGroups() {
  return {{15.0, 0.05, 1.98},
          {13.3, 0.15, 2.23},
          {10.0, 0.30, 2.77},
          {6.3, 0.25, 2.47},
          {2.5, 0.25, 3.54}};
}

const char* ScaleName(Scale scale) {
  switch (scale) {
    case Scale::kSmoke:
      return "smoke";
    case Scale::kStandard:
      return "standard";
    case Scale::kPaper:
      return "paper";
    case Scale::kTiny:
      return "tiny";
  }
  return "?";
}

const std::vector<std::string>& ScaleNames() {
  static const std::vector<std::string> names = {"tiny", "smoke", "standard", "paper"};
  return names;
}

absl::StatusOr<Scale> ParseScale(const std::string& name) {
  if (name == "smoke") return Scale::kSmoke;
  if (name == "standard") return Scale::kStandard;
  if (name == "paper") return Scale::kPaper;
  if (name == "tiny") return Scale::kTiny;
  return absl::InvalidArgumentError(
      absl::StrFormat("scale=%s must be one of %s", name, absl::StrJoin(ScaleNames(), ", ")));
}

namespace {

std::string PaperSpec(double mu_r, double mu_s, double f) {
  return absl::StrFormat(
      "normal=hysteretic_linear(restitution=0.3) tangential=coulomb_spring(mu_s=%g) "
      "rolling=rolling_epsd(mu_r=%g) adhesion=adhesion_constant(f=%g,distance_fraction=0.5) "
      "body=gravity",
      mu_s, mu_r, f);
}

}  // namespace

std::string OreModel::DefaultModelSpec() { return PaperSpec(0.69, 0.9, 0.58); }

const std::vector<NamedModel>& NamedModels() {
  static const std::vector<NamedModel> models = {
      {"paper", PaperSpec(0.69, 0.9, 0.58), "the paper's Solution 2 (its best fit), the default"},
      {"paper-solution-1", PaperSpec(0.89, 0.61, 0.72),
       "the paper's Table 6 Solution 1 (blocked its draw-down test)"},
      {"paper-solution-2", PaperSpec(0.69, 0.9, 0.58), "the paper's Table 6 Solution 2"},
      {"paper-solution-3", PaperSpec(0.62, 0.9, 0.60), "the paper's Table 6 Solution 3"},
  };
  return models;
}

std::string ResolveModelName(const std::string& text) {
  for (const NamedModel& m : NamedModels()) {
    if (text == m.name) return m.spec;
  }
  return text;
}

absl::StatusOr<ModelSpec> ParseModelOrName(const std::string& text) {
  const bool one_word = !text.empty() && text.find_first_of("=( ") == std::string::npos;
  if (one_word && ResolveModelName(text) == text) {
    std::vector<std::string> names;
    for (const NamedModel& m : NamedModels()) names.push_back(m.name);
    const std::string closest = ClosestName(text, names);
    return absl::InvalidArgumentError(absl::StrFormat(
        "model: '%s' is neither a named model nor a spec (slot=effect(...) ...)%s; named "
        "models: %s",
        text, closest.empty() ? "" : "; did you mean '" + closest + "'?", JoinNames(names)));
  }
  return ParseModelSpec(ResolveModelName(text));
}

absl::Status CheckRange(const std::string& name, double value, double lo, double hi,
                        const std::string& unit) {
  if (std::isfinite(value) && value >= lo && value <= hi) return absl::OkStatus();
  return absl::InvalidArgumentError(
      absl::StrFormat("%s=%g must be in [%g, %g] %s", name, value, lo, hi, unit));
}

namespace {

// An ore field named after a role sets the one parameter of the model declaring that role.
absl::Status SetShortcut(ModelSpec& model, const char* role, std::optional<double> given) {
  if (!given) return absl::OkStatus();
  const double value = *given;
  const char* field = role;
  absl::StatusOr<std::pair<EffectUse*, int>> param = FindModelParamByRole(model, role);
  if (!param.ok()) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "%s=%g needs a model with an effect whose parameter is the %s: %s", field, value, role,
        param.status().message()));
  }
  const ParamSpec& spec = param->first->info().params[param->second];
  if (absl::Status s = CheckParamValue(spec, value, field); !s.ok()) return s;
  param->first->given[param->second] = value;
  return absl::OkStatus();
}

}  // namespace

absl::StatusOr<BoundModel> BindOreModel(const OreModel& ore) {
  if (ore.groups.empty() || ore.groups.size() > 32) {
    return absl::InvalidArgumentError(
        absl::StrFormat("groups: %d size groups given; 1 to 32 are allowed", ore.groups.size()));
  }
  double total = 0.0;
  for (size_t g = 0; g < ore.groups.size(); ++g) {
    const SizeGroup& s = ore.groups[g];
    const std::string where = absl::StrFormat("groups[%d]", g);
    if (absl::Status st = CheckRange(where + ".diameter_mm", s.diameter_mm, 0.1, 500.0, "mm");
        !st.ok())
      return st;
    if (absl::Status st = CheckRange(where + ".mass_fraction", s.mass_fraction, 0.0, 1.0, "-");
        !st.ok())
      return st;
    if (absl::Status st = CheckRange(where + ".grade_g_t", s.grade_g_t, 0.0, 1.0e6, "g/t");
        !st.ok())
      return st;
    total += s.mass_fraction;
  }
  if (std::abs(total - 1.0) > 1e-6) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "groups: mass_fraction sums to %.9g; it must sum to 1 within 1e-6", total));
  }
  for (auto [name, value, lo, hi, unit] :
       {std::tuple{"density", ore.density, 100.0, 30000.0, "kg/m^3"},
        std::tuple{"particle_youngs", ore.particle_youngs, 1.0e4, 1.0e12, "Pa"},
        std::tuple{"wall_youngs", ore.wall_youngs, 1.0e4, 1.0e13, "Pa"},
        std::tuple{"poisson_ratio", ore.poisson_ratio, 0.0, 0.49, "-"},
        std::tuple{"belt_friction", ore.belt_friction, 0.0, 10.0, "-"},
        std::tuple{"wall_friction", ore.wall_friction, 0.0, 10.0, "-"}}) {
    if (absl::Status st = CheckRange(name, value, lo, hi, unit); !st.ok()) return st;
  }
  if (ore.steps_per_stage != std::floor(ore.steps_per_stage) ||
      !(ore.steps_per_stage >= kMinStepsPerResolvedTime && ore.steps_per_stage <= 1000)) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "steps_per_stage=%g must be a whole number in [%d, 1000] (time steps per resolved "
        "contact stage)",
        ore.steps_per_stage, kMinStepsPerResolvedTime));
  }
  // ParseModelSpec's errors already begin with "model: ".
  absl::StatusOr<ModelSpec> model = ParseModelOrName(ore.model_spec);
  if (!model.ok()) return model.status();
  // The field names are the parameters' declared roles (ParamSpec::role).
  if (absl::Status s = SetShortcut(*model, kRollingFriction, ore.rolling_friction); !s.ok()) return s;
  if (absl::Status s = SetShortcut(*model, kSlidingFriction, ore.sliding_friction); !s.ok()) return s;
  if (absl::Status s = SetShortcut(*model, kAttractiveForce, ore.attractive_force); !s.ok()) return s;

  BoundModel bound;
  bound.materials = {{"ore", ore.density, ore.particle_youngs, ore.poisson_ratio},
                     {"belt", 1200.0, ore.wall_youngs, ore.poisson_ratio},
                     {"steel", 7800.0, ore.wall_youngs, ore.poisson_ratio}};
  for (Material& m : bound.materials) {
    if (auto it = ore.material_properties.find(m.name); it != ore.material_properties.end()) {
      m.properties = it->second;
    }
  }
  bound.model = std::move(*model);
  bound.steps_per_resolved_time = static_cast<int>(ore.steps_per_stage);
  // The paper's boundary frictions replace the particle-particle value for walls; a
  // model without a Coulomb law (frictionless) has nothing to override.
  if (absl::StatusOr<std::pair<EffectUse*, int>> sliding =
          FindModelParamByRole(bound.model, kSlidingFriction);
      sliding.ok()) {
    const std::string name =
        sliding->first->info().name + "." + sliding->first->info().params[sliding->second].name;
    bound.overrides.push_back({kOre, kBelt, name, ore.belt_friction});
    bound.overrides.push_back({kOre, kSteel, name, ore.wall_friction});
  }
  return bound;
}

SimulationConfig ConfigFromModel(const BoundModel& bound, int threads, int64_t max_particles) {
  SimulationConfig config;
  config.materials = bound.materials;
  config.model = bound.model;
  config.overrides = bound.overrides;
  config.steps_per_resolved_time = bound.steps_per_resolved_time;
  config.threads = threads;
  config.max_particles = max_particles;
  return config;
}

StratifiedFeed::StratifiedFeed(const std::vector<SizeGroup>& groups, double density) {
  for (const SizeGroup& g : groups) {
    const double d = g.diameter_mm * 1e-3;
    fraction_.push_back(g.mass_fraction);
    particle_mass_.push_back(density * M_PI / 6.0 * d * d * d);
    owed_.push_back(0.0);
  }
}

void StratifiedFeed::RandomisePhase(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> phase(-0.5, 0.5);
  for (size_t g = 0; g < owed_.size(); ++g) owed_[g] = phase(rng) * particle_mass_[g];
}

std::vector<uint8_t> StratifiedFeed::Next(double mass) {
  std::vector<uint8_t> out;
  for (size_t g = 0; g < owed_.size(); ++g) {
    owed_[g] += fraction_[g] * mass;
    while (owed_[g] > 0.5 * particle_mass_[g]) {
      out.push_back(static_cast<uint8_t>(g));
      owed_[g] -= particle_mass_[g];
    }
  }
  return out;
}

Placement PlaceSpheres(const std::vector<double>& radii, const Vec3& box_min, const Vec3& box_max,
                       const std::vector<std::pair<Vec3, double>>& obstacles, std::mt19937_64& rng,
                       int attempts, const std::function<bool(const Vec3&, double)>& inside) {
  std::vector<size_t> order(radii.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](size_t a, size_t b) { return radii[a] > radii[b]; });
  Placement out;
  // Overlap checks go through a hash grid of cells one largest diameter wide, so a
  // candidate meets only the spheres of its 27 neighbouring cells: the accept/reject
  // decisions are those of the all-pairs test, at a cost linear in the count.
  double largest = 0.0;
  for (double r : radii) largest = std::max(largest, r);
  for (const auto& [q, rq] : obstacles) largest = std::max(largest, rq);
  const double cell = std::max(2.0 * largest, 1e-9);
  std::unordered_map<int64_t, std::vector<std::pair<Vec3, double>>> grid;
  const auto key = [&](int64_t i, int64_t j, int64_t k) {
    return ((i & 0x1FFFFF) << 42) | ((j & 0x1FFFFF) << 21) | (k & 0x1FFFFF);
  };
  const auto cell_of = [&](double v) { return static_cast<int64_t>(std::floor(v / cell)); };
  const auto insert = [&](const Vec3& p, double r) {
    grid[key(cell_of(p.x()), cell_of(p.y()), cell_of(p.z()))].push_back({p, r});
  };
  for (const auto& [q, rq] : obstacles) insert(q, rq);
  const auto free_at = [&](const Vec3& p, double r) {
    const int64_t ci = cell_of(p.x()), cj = cell_of(p.y()), ck = cell_of(p.z());
    for (int64_t i = ci - 1; i <= ci + 1; ++i) {
      for (int64_t j = cj - 1; j <= cj + 1; ++j) {
        for (int64_t k = ck - 1; k <= ck + 1; ++k) {
          const auto it = grid.find(key(i, j, k));
          if (it == grid.end()) continue;
          for (const auto& [q, rq] : it->second) {
            if ((p - q).squaredNorm() < (r + rq) * (r + rq)) return false;
          }
        }
      }
    }
    return true;
  };
  // Not std::uniform_real_distribution: its output is the library's choice, and the
  // same seed must give the same feed everywhere.
  const auto unit = [](std::mt19937_64& g) { return double(g() >> 11) * 0x1.0p-53; };
  for (size_t k : order) {
    const double r = radii[k];
    const Vec3 lo = box_min + Vec3::Constant(r), hi = box_max - Vec3::Constant(r);
    if ((hi.array() < lo.array()).any()) continue;
    for (int a = 0; a < attempts; ++a) {
      const Vec3 p(lo.x() + unit(rng) * (hi.x() - lo.x()), lo.y() + unit(rng) * (hi.y() - lo.y()),
                   lo.z() + unit(rng) * (hi.z() - lo.z()));
      if (inside && !inside(p, r)) continue;
      if (!free_at(p, r)) continue;
      insert(p, r);
      out.positions.push_back(p);
      out.placed.push_back(k);
      break;
    }
  }
  return out;
}

}  // namespace dem::scenario
