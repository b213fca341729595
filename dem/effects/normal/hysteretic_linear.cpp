#include "dem/effects/normal/hysteretic_linear.h"

#include "dem/effects/normal/body_stiffness.h"

#include <algorithm>
#include <cmath>

namespace dem {
namespace {

struct PairConstants {
  double youngs_i, youngs_j;  // Pa
  double restitution;
  double inv_restitution_sq;
  double multiplier;
};

class HystereticLinear final : public NormalEffect {
 public:
  explicit HystereticLinear(std::vector<PairConstants> pairs) : pairs_(std::move(pairs)) {}

  double LoadingStiffness(const PairConstants& c, double radius_i, double radius_j) const {
    return c.multiplier * SeriesBodyStiffness(c.youngs_i, radius_i, c.youngs_j, radius_j);
  }

  void Compute(ContactBlock& b) const override {
    for (int k = 0; k < b.count; ++k) {
      const PairConstants& c = pairs_[b.pair_type[k]];
      double* h = b.history[k] + history_offset_;  // [0] previous force, [1] previous overlap
      const double loading = LoadingStiffness(c, b.radius_i[k], b.radius_j[k]);
      const double unloading = loading * c.inv_restitution_sq;
      b.normal_stiffness[k] = loading;
      b.normal_damping[k] = 0.0;
      const double s = b.overlap[k];
      if (s <= 0.0) {
        h[0] = 0.0;
        h[1] = 0.0;
        b.normal_force[k] = 0.0;
        b.elastic_energy[k] = 0.0;
        continue;
      }
      const double force = std::max(std::min(h[0] + unloading * (s - h[1]), loading * s), 0.0);
      h[0] = force;
      h[1] = s;
      b.normal_force[k] = force;
      b.elastic_energy[k] = 0.5 * force * force / unloading;
    }
  }

  double ResolvedTime(const PairProbe& p) const override {
    const PairConstants& c = pairs_[p.pair_type];
    return c.restitution * LoadingQuarterPeriod(p);
  }
  double ContactDuration(const PairProbe& p) const override {
    const PairConstants& c = pairs_[p.pair_type];
    return (1.0 + c.restitution) * LoadingQuarterPeriod(p);
  }

 private:
  double LoadingQuarterPeriod(const PairProbe& p) const {
    const PairConstants& c = pairs_[p.pair_type];
    const double radius_j = p.is_wall ? p.radius_i : p.radius_j;
    const double reduced_mass = p.is_wall ? p.mass_i : p.mass_i * p.mass_j / (p.mass_i + p.mass_j);
    return 0.5 * kPi * std::sqrt(reduced_mass / LoadingStiffness(c, p.radius_i, radius_j));
  }

  std::vector<PairConstants> pairs_;
};

std::unique_ptr<NormalEffect> Make(const BindContext& ctx, const std::vector<ParamValues>& values) {
  std::vector<PairConstants> pairs(values.size());
  for (int a = 0; a < ctx.material_count; ++a) {
    for (int b = 0; b < ctx.material_count; ++b) {
      const int t = ctx.PairType(a, b);
      const double e = values[t][0];
      pairs[t] = {ctx.youngs_modulus[a], ctx.youngs_modulus[b], e, 1.0 / (e * e), values[t][1]};
    }
  }
  return std::make_unique<HystereticLinear>(std::move(pairs));
}

}  // namespace

EffectEntry HystereticLinearEffect() {
  EffectInfo info;
  info.name = "hysteretic_linear";
  info.slot = Slot::kNormal;
  info.scope = Scope::kBoth;
  info.summary =
      "Walton-Braun hysteretic linear spring: loading stiffness from E and diameter in series, "
      "unloading stiffness Knl/e^2, no viscous term (Rocky's default)";
  info.citation = "Walton & Braun (1986) J. Rheol. 30:949; Rocky DEM technical manual";
  info.params = {
      {"restitution", "-", "coefficient of restitution e", 0.3, 0.01, 1.0, true},
      {"stiffness_multiplier", "-", "scales the loading stiffness (numerical softening)", 1.0,
       1e-6, 1e3},
  };
  info.history_size = 2;
  return {info, {.make_normal = Make}};
}

}  // namespace dem
