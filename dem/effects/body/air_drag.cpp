// air_drag: still-air drag on each sphere, its registration and its analytic case.
#include <cmath>

#include "dem/effects/effect.h"
#include "dem/particles.h"
#include "dem/validation/experiments.h"

namespace dem {
namespace {

const EffectInfo& Info() {
  static const EffectInfo info{
      .name = "air_drag",
      .slot = Slot::kBody,
      .summary = "still-air drag: F = -1/2 rho Cd A |v| v, Cd Schiller-Naumann below Re 1000, 0.44 above",
      .citation = "Schiller & Naumann (1933) Z. Ver. Dtsch. Ing. 77:318",
      .params =
          {
              // Diagnosed up to ten times still air's density: drag stronger than still
              // air's (air a falling stream entrains, fines' wake) shows as a larger rho.
              {.name = "air_density", .unit = "kg/m^3", .description = "density of the air",
               .default_value = 1.2, .min = 0.0, .max = 100.0, .per_pair = false,
               .diagnose = Span{0.0, 12.0}},
              {.name = "air_viscosity", .unit = "Pa s",
               .description = "dynamic viscosity of the air", .default_value = 1.81e-5,
               .min = 1e-7, .max = 1.0, .per_pair = false},
              {.name = "drag_law", .unit = "-", .description = "drag coefficient law", .max = 1,
               .choices = {"schiller_naumann", "newton"}, .per_pair = false},
          },
  };
  return info;
}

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

std::unique_ptr<BodyEffect> Make(const BindContext&, const ParamValues& values) {
  const NamedValues v(Info(), values);
  return std::make_unique<AirDrag>(v["air_density"], v["air_viscosity"], v.Choice("drag_law"));
}

std::vector<ValidationRecord> DragTerminal() {
  const double d = 2.5e-3, rho = 2830, rho_air = 1.2, mu_air = 1.81e-5, g = 9.81;
  const double mass = SphereMass(d / 2, rho);
  auto drag = [&](double v) {
    const double re = rho_air * v * d / mu_air;
    const double cd = re >= 1000 ? 0.44 : 24 / re * (1 + 0.15 * std::pow(re, 0.687));
    return 0.5 * rho_air * cd * 0.25 * kPi * d * d * v * v;
  };
  double lo = 0.0, hi = 100.0;
  for (int k = 0; k < 200; ++k) {
    const double mid = 0.5 * (lo + hi);
    (drag(mid) < mass * g ? lo : hi) = mid;
  }
  const double terminal = 0.5 * (lo + hi);
  // Free flight has no contact to resolve: a step far above the contact law's is forced.
  auto sim = Build("normal=hysteretic_linear(restitution=0.3) body=gravity body=air_drag", {},
                   {Sphere(Vec3::Zero(), d / 2)}, 10, 1e-4, true);
  RunOrDie(*sim, 150000);
  return {Check("drag_terminal_velocity_2.5mm", terminal, -sim->particles().velocity[0].z(), 0.01 * terminal, "m/s")};
}

}  // namespace

EffectEntry AirDragEffect() {
  return {Info(), {.make_body = Make}, {"drag_terminal_velocity", DragTerminal}};
}

}  // namespace dem
