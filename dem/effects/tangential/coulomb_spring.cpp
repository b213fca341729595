#include "dem/effects/tangential/coulomb_spring.h"

#include <cmath>

namespace dem {
namespace {

enum SpringUpdate { kRotate = 0, kProject = 1 };

struct PairConstants {
  double stiffness_ratio, mu_s, mu_d;
  bool dashpot;
  int update;
};

// Keeps the stored spring force in the current tangent plane: 'rotate' keeps its
// magnitude (Rocky), 'project' drops the normal component (LIGGGHTS).
inline Vec3 IntoTangentPlane(const Vec3& force, const Vec3& n, int update) {
  const Vec3 projected = force - force.dot(n) * n;
  if (update == kProject) return projected;
  const double projected_sq = projected.squaredNorm();
  if (projected_sq <= 0.0) return projected;
  return projected * std::sqrt(force.squaredNorm() / projected_sq);
}

class CoulombSpring final : public ContactEffect {
 public:
  explicit CoulombSpring(std::vector<PairConstants> pairs) : pairs_(std::move(pairs)) {}

  void Compute(ContactBlock& b) const override {
    for (int k = 0; k < b.count; ++k) {
      double* h = b.history[k] + history_offset_;  // spring force on i, N
      if (b.overlap[k] <= 0.0) {
        h[0] = h[1] = h[2] = 0.0;
        b.tangential_force[k].setZero();
        continue;
      }
      const PairConstants& c = pairs_[b.pair_type[k]];
      const Vec3& n = b.normal[k];
      const Vec3& slip = b.tangential_velocity[k];
      const double kt = c.stiffness_ratio * b.normal_stiffness[k];
      Vec3 spring = IntoTangentPlane(Vec3(h[0], h[1], h[2]), n, c.update) - kt * b.dt * slip;
      const double cap_static = c.mu_s * b.friction_load[k];
      const double spring_sq = spring.squaredNorm();
      Vec3 total;
      if (spring_sq > cap_static * cap_static) {
        // Sliding: the spring stays stretched at the dynamic limit, no dashpot.
        const double cap_dynamic = c.mu_d * b.friction_load[k];
        spring *= cap_dynamic / std::sqrt(spring_sq);
        total = spring;
      } else {
        total = spring;
        if (c.dashpot) total -= b.normal_damping[k] * slip;
      }
      h[0] = spring.x();
      h[1] = spring.y();
      h[2] = spring.z();
      b.tangential_force[k] = total;
    }
  }

 private:
  std::vector<PairConstants> pairs_;
};

std::unique_ptr<ContactEffect> Make(const BindContext&, const std::vector<ParamValues>& values) {
  std::vector<PairConstants> pairs;
  pairs.reserve(values.size());
  for (const ParamValues& v : values) {
    pairs.push_back({v[0], v[1], v[2], v[3] > 0.5, static_cast<int>(v[4])});
  }
  return std::make_unique<CoulombSpring>(std::move(pairs));
}

}  // namespace

EffectEntry CoulombSpringEffect() {
  EffectInfo info;
  info.name = "coulomb_spring";
  info.slot = Slot::kTangential;
  info.scope = Scope::kBoth;
  info.summary =
      "incremental linear tangential spring Kt = rK Knl, capped at mu F_n (Coulomb), "
      "optionally with LIGGGHTS' tangential dashpot while sticking";
  info.citation = "Cundall & Strack (1979) Geotechnique 29:47; Rocky DEM technical manual";
  info.params = {
      {"stiffness_ratio", "-", "rK = Kt / Knl", 1.0, 1e-3, 10.0},
      {"mu_s", "-", "static (sliding) friction coefficient", 0.5, 0.0, 10.0, true},
      {"mu_d", "-", "dynamic friction coefficient (default: mu_s)", 0.5, 0.0, 10.0, false, "mu_s"},
      {"dashpot", "-", "tangential damping gamma_t = gamma_n while sticking", 0, 0, 1, false, "",
       {"off", "on"}},
      {"spring_update", "-", "how the stored spring follows the tangent plane", 0, 0, 1, false, "",
       {"rotate", "project"}},
  };
  info.history_size = 3;
  info.odd_history = {0, 1, 2};
  return {info, {.make_contact = Make}};
}

}  // namespace dem
