#include "dem/effects/rolling/rolling_epsd.h"

#include <cmath>

namespace dem {
namespace {

enum StiffnessRule { kTangential = 0, kEpsd = 1 };

struct PairConstants {
  double mu_r, stiffness_ratio, damping_ratio;
  int rule;
};

class RollingEpsd final : public ContactEffect {
 public:
  explicit RollingEpsd(std::vector<PairConstants> pairs) : pairs_(std::move(pairs)) {}

  void Compute(ContactBlock& b) const override {
    for (int k = 0; k < b.count; ++k) {
      double* h = b.history[k] + history_offset_;  // spring torque on i, N m
      if (b.overlap[k] <= 0.0) {
        h[0] = h[1] = h[2] = 0.0;
        b.rolling_torque[k].setZero();
        continue;
      }
      const PairConstants& c = pairs_[b.pair_type[k]];
      const Vec3& n = b.normal[k];
      const double r_star = b.reduced_radius[k];
      const double kr = c.rule == kTangential
                            ? c.stiffness_ratio * b.normal_stiffness[k] * r_star * r_star
                            : 2.25 * b.normal_stiffness[k] * c.mu_r * c.mu_r * r_star * r_star;
      Vec3 spring(h[0], h[1], h[2]);
      spring -= spring.dot(n) * n;
      spring -= kr * b.dt * b.rolling_velocity[k];
      const double cap = c.mu_r * r_star * b.friction_load[k];
      const double spring_sq = spring.squaredNorm();
      Vec3 total = spring;
      if (spring_sq > cap * cap) {
        spring *= cap / std::sqrt(spring_sq);
        total = spring;
      } else if (c.damping_ratio > 0.0) {
        total -= c.damping_ratio * 2.0 * std::sqrt(b.reduced_inertia[k] * kr) * b.rolling_velocity[k];
      }
      h[0] = spring.x();
      h[1] = spring.y();
      h[2] = spring.z();
      b.rolling_torque[k] = total;
    }
  }

 private:
  std::vector<PairConstants> pairs_;
};

std::unique_ptr<ContactEffect> Make(const BindContext&, const std::vector<ParamValues>& values) {
  std::vector<PairConstants> pairs;
  pairs.reserve(values.size());
  for (const ParamValues& v : values) pairs.push_back({v[0], v[1], v[2], static_cast<int>(v[3])});
  return std::make_unique<RollingEpsd>(std::move(pairs));
}

}  // namespace

EffectEntry RollingEpsdEffect() {
  EffectInfo info;
  info.name = "rolling_epsd";
  info.slot = Slot::kRolling;
  info.scope = Scope::kBoth;
  info.summary =
      "elastic-plastic spring rolling resistance (type C): Kr = rK Knl R*^2, torque capped at "
      "mu_r R* F_n; LIGGGHTS epsd stiffness 2.25 Knl mu_r^2 R*^2 and a rolling dashpot as options";
  info.citation = "Ai, Chen, Rotter & Ooi (2011) Powder Technol. 206:269 (model C)";
  info.params = {
      {"mu_r", "-", "rolling friction coefficient", 0.3, 0.0, 10.0, true},
      {"stiffness_ratio", "-", "rK in Kr = rK Knl R*^2", 1.0, 1e-3, 10.0},
      {"damping_ratio", "-", "eta_r of the rolling dashpot (0: none, Rocky)", 0.0, 0.0, 10.0},
      {"stiffness", "-", "rolling stiffness rule", 0, 0, 1, false, "", {"tangential", "epsd"}},
  };
  info.history_size = 3;
  info.odd_history = {0, 1, 2};
  return {info, {.make_contact = Make}};
}

}  // namespace dem
