#include "dem/effects/adhesion/capillary_bridge.h"

#include <algorithm>
#include <cmath>

namespace dem {
namespace {

struct PairConstants {
  double liquid_fraction, surface_tension, contact_angle;
};

// Pendular liquid bridge: forms at contact, pulls 2 pi R* gamma cos(theta) at contact and
// decays with the gap as Willett et al. (2000) fitted; ruptures at (1 + theta/2) V^(1/3).
class CapillaryBridge final : public ContactEffect {
 public:
  CapillaryBridge(std::vector<PairConstants> pairs, double largest_radius)
      : pairs_(std::move(pairs)) {
    for (const PairConstants& c : pairs_) {
      range_ = std::max(range_, RuptureDistance(c, largest_radius));
    }
  }

  static double BridgeVolume(const PairConstants& c, double smaller_radius) {
    return c.liquid_fraction * 4.0 / 3.0 * kPi * smaller_radius * smaller_radius * smaller_radius;
  }
  static double RuptureDistance(const PairConstants& c, double smaller_radius) {
    return (1.0 + 0.5 * c.contact_angle) * std::cbrt(BridgeVolume(c, smaller_radius));
  }

  void Compute(ContactBlock& b) const override {
    for (int k = 0; k < b.count; ++k) {
      double* h = b.history[k] + history_offset_;  // [0] 1 while the bridge exists
      const PairConstants& c = pairs_[b.pair_type[k]];
      const double s = b.overlap[k];
      if (s > 0.0) h[0] = 1.0;
      if (h[0] == 0.0) continue;
      const double smaller = b.is_wall[k] ? b.radius_i[k] : std::min(b.radius_i[k], b.radius_j[k]);
      const double volume = BridgeVolume(c, smaller);
      const double gap = std::max(-s, 0.0);
      if (gap > RuptureDistance(c, smaller)) {
        h[0] = 0.0;
        continue;
      }
      const double r_star = b.reduced_radius[k];
      const double scaled_gap = 0.5 * gap * std::sqrt(r_star / volume);
      const double at_contact = 2.0 * kPi * r_star * c.surface_tension * std::cos(c.contact_angle);
      b.adhesion_force[k] -= at_contact / (1.0 + 2.1 * scaled_gap + 10.0 * scaled_gap * scaled_gap);
    }
  }

  double InteractionRange() const override { return range_; }

 private:
  std::vector<PairConstants> pairs_;
  double range_ = 0.0;
};

std::unique_ptr<ContactEffect> Make(const BindContext& ctx, const std::vector<ParamValues>& values) {
  std::vector<PairConstants> pairs;
  for (const ParamValues& v : values) pairs.push_back({v[0], v[1], v[2]});
  return std::make_unique<CapillaryBridge>(std::move(pairs), ctx.largest_radius);
}

}  // namespace

EffectEntry CapillaryBridgeEffect() {
  EffectInfo info;
  info.name = "capillary_bridge";
  info.slot = Slot::kAdhesion;
  info.scope = Scope::kBoth;
  info.summary =
      "pendular liquid bridge: 2 pi R* gamma cos(theta) at contact, Willett gap decay, rupture at "
      "(1 + theta/2) V^(1/3); its ratio to weight falls as 1/d^2";
  info.citation =
      "Willett, Adams, Johnson & Seville (2000) Langmuir 16:9396; Lian, Thornton & Adams (1993) "
      "J. Colloid Interface Sci. 161:138";
  info.params = {
      {"liquid_fraction", "-", "bridge volume as a fraction of the smaller sphere's volume", 0.01,
       0.0, 0.5},
      {"surface_tension", "N/m", "liquid surface tension", 0.072, 0.0, 1.0},
      {"contact_angle", "rad", "solid-liquid contact angle", 0.349, 0.0, 1.5},
  };
  info.history_size = 1;
  return {info, {.make_contact = Make}};
}

}  // namespace dem
