#include "dem/effects/body/gravity.h"

#include "dem/particles.h"

namespace dem {
namespace {

class Gravity final : public BodyEffect {
 public:
  explicit Gravity(const Vec3& g) : g_(g) {}
  void AddForces(const ParticleStore& p, size_t begin, size_t end, Vec3* force) const override {
    for (size_t k = begin; k < end; ++k) force[k] += p.mass[k] * g_;
  }
  double PotentialEnergy(const ParticleStore& p, size_t k) const override {
    return -p.mass[k] * g_.dot(p.position[k]);
  }

 private:
  Vec3 g_;
};

std::unique_ptr<BodyEffect> Make(const BindContext&, const ParamValues& v) {
  return std::make_unique<Gravity>(Vec3(v[0], v[1], v[2]));
}

}  // namespace

EffectEntry GravityEffect() {
  EffectInfo info;
  info.name = "gravity";
  info.slot = Slot::kBody;
  info.summary = "uniform gravitational acceleration";
  info.citation = "-";
  info.params = {
      {"gx", "m/s^2", "x component", 0.0, -1e3, 1e3, false, "", {}, false},
      {"gy", "m/s^2", "y component", 0.0, -1e3, 1e3, false, "", {}, false},
      {"gz", "m/s^2", "z component", -9.81, -1e3, 1e3, false, "", {}, false},
  };
  return {info, {.make_body = Make}};
}

}  // namespace dem
