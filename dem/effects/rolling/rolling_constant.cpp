#include "dem/effects/rolling/rolling_constant.h"

#include <algorithm>
#include <cmath>

namespace dem {
namespace {

class RollingConstant final : public ContactEffect {
 public:
  explicit RollingConstant(std::vector<double> mu_r) : mu_r_(std::move(mu_r)) {}

  void Compute(ContactBlock& b) const override {
    for (int k = 0; k < b.count; ++k) {
      const Vec3& w = b.rolling_velocity[k];
      const double w_norm = w.norm();
      if (b.overlap[k] <= 0.0 || w_norm <= 0.0) {
        b.rolling_torque[k].setZero();
        continue;
      }
      // Type A chatters at rest: the torque may not reverse the relative rotation within one
      // step, so it is limited to the torque that just stops it (I* |w| / dt).
      const double limit = mu_r_[b.pair_type[k]] * b.reduced_radius[k] * b.friction_load[k];
      const double stopping = b.reduced_inertia[k] * w_norm / b.dt;
      b.rolling_torque[k] = -std::min(limit, stopping) / w_norm * w;
    }
  }

 private:
  std::vector<double> mu_r_;
};

std::unique_ptr<ContactEffect> Make(const BindContext&, const std::vector<ParamValues>& values) {
  std::vector<double> mu_r;
  for (const ParamValues& v : values) mu_r.push_back(v[0]);
  return std::make_unique<RollingConstant>(std::move(mu_r));
}

}  // namespace

EffectEntry RollingConstantEffect() {
  EffectInfo info;
  info.name = "rolling_constant";
  info.slot = Slot::kRolling;
  info.scope = Scope::kBoth;
  info.summary =
      "constant directional rolling torque (type A): M = -mu_r R* F_n w/|w|, limited to the "
      "torque that stops the relative rotation in one step";
  info.citation = "Ai, Chen, Rotter & Ooi (2011) Powder Technol. 206:269 (model A)";
  info.params = {{"mu_r", "-", "rolling friction coefficient", 0.3, 0.0, 10.0, true}};
  return {info, {.make_contact = Make}};
}

}  // namespace dem
