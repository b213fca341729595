// rolling_viscous: a rolling resistance that grows with the rolling speed, the viscoelastic
// rolling friction of Brilliantov & Poeschel (a sphere rolling on a viscoelastic surface,
// a rubber belt, loses energy to the deformation it drags along, in proportion to how
// fast it rolls). The catalogue's rolling laws are constant in the speed; this one is not.
// The effect docs/loop-tutorial.md adds when diagnose finds none that explains a roll.
#include <algorithm>
#include <cmath>

#include "dem/effects/effect.h"
#include "dem/validation/experiments.h"

namespace dem {
namespace {

const EffectInfo& Info() {
  static const EffectInfo info{
      .name = "rolling_viscous",
      .slot = Slot::kRolling,
      .scope = Scope::kBoth,
      .summary = "viscous rolling resistance: M = -k R* F (R* w), a rolling friction coefficient "
                 "k R*|w| proportional to the rolling speed; limited to I* |w|/dt",
      .citation = "Brilliantov & Poeschel (1998) Europhys. Lett. 42:511",
      .params = {{.name = "k", .unit = "s/m",
                  .description = "rolling friction coefficient per rolling speed",
                  .default_value = 0.5, .min = 0.0, .max = 100.0, .required = true,
                  .diagnose = Span{0.05, 5.0}}},
      .reads = {{Handoff::kFrictionLoad, ""}},
  };
  return info;
}

class RollingViscous final : public ContactEffect {
 public:
  explicit RollingViscous(std::vector<double> k) : k_(std::move(k)) {}

  void Compute(ContactBlock& b) const override {
    for (int c = 0; c < b.count; ++c) {
      const Vec3& w = b.rolling_velocity[c];
      const double w_norm = w.norm();
      if (b.overlap[c] <= 0.0 || w_norm <= 0.0) {
        b.rolling_torque[c].setZero();
        continue;
      }
      const double r = b.reduced_radius[c];
      const double torque = k_[b.pair_type[c]] * r * b.friction_load[c] * r * w_norm;
      // As rolling_constant: never more than stops the relative rotation in one step.
      const double stopping = b.reduced_inertia[c] * w_norm / b.dt;
      b.rolling_torque[c] = -std::min(torque, stopping) / w_norm * w;
    }
  }

 private:
  std::vector<double> k_;
};

std::unique_ptr<ContactEffect> Make(const BindContext&, const std::vector<ParamValues>& values) {
  std::vector<double> k;
  for (const ParamValues& v : values) k.push_back(NamedValues(Info(), v)["k"]);
  return std::make_unique<RollingViscous>(std::move(k));
}

// A sphere rolling on a plane at v0: (m + I/r^2) a = M/r = k m g v, so v decays as
// exp(-5/7 k g t) and it rolls 7 v0 / (5 k g) in all.
std::vector<ValidationRecord> RollingDecay() {
  const double k = 1.0, v0 = 0.5, g = 9.81;
  const double expected = 7.0 * v0 / (5.0 * k * g);
  return {Check("rolling_viscous_roll_distance", expected,
                RollingStopDistance("rolling=rolling_viscous(k=1)"), 0.02 * expected, "m")};
}

}  // namespace

EffectEntry RollingViscousEffect() {
  return {Info(), {.make_contact = Make}, {"rolling_viscous_roll_distance", RollingDecay}};
}

}  // namespace dem
