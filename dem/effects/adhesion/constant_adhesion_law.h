#pragma once
// The constant adhesion law shared by adhesion_constant (particle-particle) and
// adhesion_wall (particle-wall): while the surface gap is below the adhesive
// distance, an attraction f m_eff g along -n (Rocky's constant model).
#include <algorithm>
#include <memory>
#include <vector>

#include "dem/effects/effect.h"

namespace dem::constant_adhesion {

enum EffectiveMass { kMinimum = 0, kReduced = 1 };

struct PairConstants {
  double weight_fraction;  // f
  double distance;         // m
  int mass_rule;
};

class Law final : public ContactEffect {
 public:
  explicit Law(std::vector<PairConstants> pairs) : pairs_(std::move(pairs)) {
    for (const PairConstants& c : pairs_) range_ = std::max(range_, c.distance);
  }

  void Compute(ContactBlock& b) const override {
    for (int k = 0; k < b.count; ++k) {
      const PairConstants& c = pairs_[b.pair_type[k]];
      if (-b.overlap[k] >= c.distance) continue;
      double mass;
      if (b.is_wall[k]) {
        mass = b.mass_i[k];
      } else if (c.mass_rule == kMinimum) {
        mass = std::min(b.mass_i[k], b.mass_j[k]);
      } else {
        mass = 2.0 * b.reduced_mass[k];
      }
      b.adhesion_force[k] -= c.weight_fraction * mass * kStandardGravity;
    }
  }

  double InteractionRange() const override { return range_; }

 private:
  std::vector<PairConstants> pairs_;
  double range_ = 0.0;
};

// values: [f, distance_fraction, (effective_mass)] per pair type.
inline std::unique_ptr<ContactEffect> Make(const BindContext& ctx,
                                           const std::vector<ParamValues>& values) {
  std::vector<PairConstants> pairs;
  for (const ParamValues& v : values) {
    const int rule = v.size() > 2 ? static_cast<int>(v[2]) : kMinimum;
    pairs.push_back({v[0], v[1] * 2.0 * ctx.smallest_radius, rule});
  }
  return std::make_unique<Law>(std::move(pairs));
}

inline std::vector<ParamSpec> CommonParams() {
  return {
      {"f", "-", "attraction as a fraction of the (effective) particle weight", 0.5, 0.0, 100.0,
       true},
      {"distance_fraction", "-", "adhesive distance as a fraction of the smallest diameter", 0.5,
       0.0, 10.0},
  };
}

inline constexpr const char* kCitation =
    "Rocky DEM technical manual, constant adhesive force model";

}  // namespace dem::constant_adhesion
