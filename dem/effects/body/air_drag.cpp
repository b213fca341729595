#include "dem/effects/body/air_drag.h"

#include <cmath>

#include "dem/particles.h"

namespace dem {
namespace {

enum DragLaw { kSchillerNaumann = 0, kNewton = 1 };

class AirDrag final : public BodyEffect {
 public:
  AirDrag(double density, double viscosity, int law)
      : density_(density), viscosity_(viscosity), law_(law) {}

  // Drag coefficient of a sphere: Schiller-Naumann below Re 1000, Newton's 0.44 above.
  static double DragCoefficient(double reynolds, int law) {
    if (law == kNewton || reynolds >= 1000.0) return 0.44;
    if (reynolds <= 0.0) return 0.0;
    return 24.0 / reynolds * (1.0 + 0.15 * std::pow(reynolds, 0.687));
  }

  void AddForces(const ParticleStore& p, size_t begin, size_t end, Vec3* force) const override {
    for (size_t k = begin; k < end; ++k) {
      const Vec3& v = p.velocity[k];
      const double speed = v.norm();
      if (speed <= 0.0) continue;
      const double d = 2.0 * p.radius[k];
      const double reynolds = density_ * speed * d / viscosity_;
      const double area = 0.25 * kPi * d * d;
      force[k] -= 0.5 * density_ * DragCoefficient(reynolds, law_) * area * speed * v;
    }
  }

 private:
  double density_, viscosity_;
  int law_;
};

std::unique_ptr<BodyEffect> Make(const BindContext&, const ParamValues& v) {
  return std::make_unique<AirDrag>(v[0], v[1], static_cast<int>(v[2]));
}

}  // namespace

EffectEntry AirDragEffect() {
  EffectInfo info;
  info.name = "air_drag";
  info.slot = Slot::kBody;
  info.summary = "still-air drag on each sphere, F = -1/2 rho Cd A |v| v";
  info.citation = "Schiller & Naumann (1933) Z. Ver. Dtsch. Ing. 77:318";
  info.params = {
      {"air_density", "kg/m^3", "density of the air", 1.2, 0.0, 100.0, false, "", {}, false},
      {"air_viscosity", "Pa s", "dynamic viscosity of the air", 1.81e-5, 1e-7, 1.0, false, "", {},
       false},
      {"drag_law", "-", "drag coefficient law", 0, 0, 1, false, "", {"schiller_naumann", "newton"},
       false},
  };
  return {info, {.make_body = Make}};
}

}  // namespace dem
