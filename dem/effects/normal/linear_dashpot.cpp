#include "dem/effects/normal/linear_dashpot.h"

#include "dem/effects/normal/body_stiffness.h"

#include <cmath>

namespace dem {
namespace {

enum StiffnessRule { kHooke = 0, kRocky = 1 };

struct PairConstants {
  double youngs_i, youngs_j, poisson_i, poisson_j;
  double damping_factor;  // 4 / (1 + (pi/ln e)^2)
  int rule;
  double characteristic_velocity;
  bool limit_force;
};

class LinearDashpot final : public NormalEffect {
 public:
  explicit LinearDashpot(std::vector<PairConstants> pairs) : pairs_(std::move(pairs)) {}

  // LIGGGHTS 'hooke': k_n = 16/15 sqrt(R*) Y* (15 m* V^2 / (16 sqrt(R*) Y*))^(1/5);
  // 'rocky': the series spring of E L per body.
  static double Stiffness(const PairConstants& c, double radius_i, double radius_j,
                          double reduced_radius, double reduced_mass) {
    if (c.rule == kRocky) return SeriesBodyStiffness(c.youngs_i, radius_i, c.youngs_j, radius_j);
    const double y_star = 1.0 / ((1.0 - c.poisson_i * c.poisson_i) / c.youngs_i +
                                 (1.0 - c.poisson_j * c.poisson_j) / c.youngs_j);
    const double root_r = std::sqrt(reduced_radius);
    const double v = c.characteristic_velocity;
    return 16.0 / 15.0 * root_r * y_star *
           std::pow(15.0 * reduced_mass * v * v / (16.0 * root_r * y_star), 0.2);
  }

  void Compute(ContactBlock& b) const override {
    for (int k = 0; k < b.count; ++k) {
      const PairConstants& c = pairs_[b.pair_type[k]];
      double* h = b.history[k] + history_offset_;  // [0] k_n, [1] gamma_n, cached per contact
      if (h[0] == 0.0) {
        h[0] = Stiffness(c, b.radius_i[k], b.radius_j[k], b.reduced_radius[k], b.reduced_mass[k]);
        h[1] = std::sqrt(c.damping_factor * b.reduced_mass[k] * h[0]);
      }
      b.normal_stiffness[k] = h[0];
      b.normal_damping[k] = h[1];
      const double s = b.overlap[k];
      if (s <= 0.0) {
        b.normal_force[k] = 0.0;
        b.elastic_energy[k] = 0.0;
        continue;
      }
      double force = h[0] * s - h[1] * b.normal_velocity[k];
      if (c.limit_force && force < 0.0) force = 0.0;
      b.normal_force[k] = force;
      b.elastic_energy[k] = 0.5 * h[0] * s * s;
    }
  }

  double ResolvedTime(const PairProbe& p) const override { return ContactDuration(p); }
  double ContactDuration(const PairProbe& p) const override {
    const PairConstants& c = pairs_[p.pair_type];
    const double radius_j = p.is_wall ? p.radius_i : p.radius_j;
    const double reduced_radius = p.is_wall ? p.radius_i : p.radius_i * p.radius_j / (p.radius_i + p.radius_j);
    const double reduced_mass = p.is_wall ? p.mass_i : p.mass_i * p.mass_j / (p.mass_i + p.mass_j);
    const double kn = Stiffness(c, p.radius_i, radius_j, reduced_radius, reduced_mass);
    const double gn = std::sqrt(c.damping_factor * reduced_mass * kn);
    const double half_gamma = gn / (2.0 * reduced_mass);
    return kPi / std::sqrt(kn / reduced_mass - half_gamma * half_gamma);
  }

 private:
  std::vector<PairConstants> pairs_;
};

std::unique_ptr<NormalEffect> Make(const BindContext& ctx, const std::vector<ParamValues>& values) {
  std::vector<PairConstants> pairs(values.size());
  for (int a = 0; a < ctx.material_count; ++a) {
    for (int b = 0; b < ctx.material_count; ++b) {
      const int t = ctx.PairType(a, b);
      const ParamValues& v = values[t];
      const double log_e = std::log(v[0]);
      const double damping_factor = v[0] >= 1.0 ? 0.0 : 4.0 / (1.0 + (kPi / log_e) * (kPi / log_e));
      pairs[t] = {ctx.youngs_modulus[a], ctx.youngs_modulus[b], ctx.poisson_ratio[a],
                  ctx.poisson_ratio[b],  damping_factor,        static_cast<int>(v[1]),
                  v[2],                  v[3] > 0.5};
    }
  }
  return std::make_unique<LinearDashpot>(std::move(pairs));
}

}  // namespace

EffectEntry LinearDashpotEffect() {
  EffectInfo info;
  info.name = "linear_dashpot";
  info.slot = Slot::kNormal;
  info.scope = Scope::kBoth;
  info.summary =
      "linear spring-dashpot with damping from e; stiffness by LIGGGHTS' Hooke rule (Y*, R*, m*, "
      "characteristic velocity) or by the E L series rule";
  info.citation = "LIGGGHTS-PUBLIC 3.8 normal_model_hooke.h; Cundall & Strack (1979)";
  info.params = {
      {"restitution", "-", "coefficient of restitution e", 0.3, 0.01, 1.0, true},
      {"stiffness", "-", "stiffness rule", 0, 0, 1, false, "", {"hooke", "rocky"}},
      {"characteristic_velocity", "m/s", "V of the Hooke rule", 2.0, 1e-6, 1e3},
      {"limit_force", "-", "clamp the force at 0 (no attraction at the end of an impact)", 0, 0,
       1, false, "", {"off", "on"}},
  };
  info.history_size = 2;
  return {info, {.make_normal = Make}};
}

}  // namespace dem
