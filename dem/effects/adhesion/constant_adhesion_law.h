#pragma once
// The constant adhesion law shared by adhesion_constant (particle-particle) and
// adhesion_wall (particle-wall): while the surface gap is below the adhesive
// distance, an attraction f m_eff g along -n (Rocky's constant model). g is the magnitude
// of the model's gravity, or the effect's reference_acceleration when that is given; a
// model with neither is refused, since a weight needs a g.
#include <algorithm>
#include <memory>
#include <string>
#include <vector>

#include "dem/effects/effect.h"

namespace dem::constant_adhesion {

enum EffectiveMass { kMinimum = 0, kReduced = 1 };

struct PairConstants {
  double weight_fraction;  // f
  double distance;         // m
  int mass_rule;
  double acceleration;     // g of the weight f m_eff g, m/s^2
};

class Law final : public ContactEffect {
 public:
  Law(std::string name, std::vector<PairConstants> pairs)
      : name_(std::move(name)), pairs_(std::move(pairs)) {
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
      b.adhesion_force[k] -= c.weight_fraction * mass * c.acceleration;
    }
  }

  double InteractionRange() const override { return range_; }

  std::string BindProblem() const override {
    for (const PairConstants& c : pairs_) {
      if (c.acceleration > 0.0) continue;
      return name_ +
             ": reference_acceleration=0 (the model's gravity) must be > 0: the model has no "
             "gravity effect or a zero one, and f is a fraction of the weight m g; add "
             "body=gravity or set reference_acceleration";
    }
    return "";
  }

 private:
  std::string name_;
  std::vector<PairConstants> pairs_;
  double range_ = 0.0;
};

// values: [f, distance_fraction, reference_acceleration, (effective_mass)] per pair type.
inline std::unique_ptr<ContactEffect> Make(const std::string& name, const BindContext& ctx,
                                           const std::vector<ParamValues>& values) {
  std::vector<PairConstants> pairs;
  for (const ParamValues& v : values) {
    const int rule = v.size() > 3 ? static_cast<int>(v[3]) : kMinimum;
    const double g = v[2] > 0.0 ? v[2] : ctx.gravity;
    // The distance is a fraction of the smallest diameter in the whole scene (the paper's
    // rule), not of the pair's: one fine particle anywhere shortens every pair's range.
    pairs.push_back({v[0], v[1] * 2.0 * ctx.smallest_radius, rule, g});
  }
  return std::make_unique<Law>(name, std::move(pairs));
}

inline std::vector<ParamSpec> CommonParams() {
  return {
      {"f", "-", "attraction as a fraction of the (effective) particle weight", 0.5, 0.0, 100.0,
       true},
      {"distance_fraction", "-",
       "adhesive distance as a fraction of the smallest particle diameter in the whole scene",
       0.5, 0.0, 10.0},
      {"reference_acceleration", "m/s^2",
       "g of the weight f m g; 0 = the magnitude of the model's gravity (required without one)",
       0.0, 0.0, 1e3, false, "", {}, false},
  };
}

inline constexpr const char* kCitation =
    "Rocky DEM technical manual, constant adhesive force model";

}  // namespace dem::constant_adhesion
