#pragma once
// The small apparatus of the analytic validation cases, shared by the effects whose case
// uses it: a head-on impact, a sphere on a tilted floor, a sphere rolling to rest, a pair
// pulled apart. Each effect's case (in its own .cpp) says which experiment, with which
// parameters, and what the closed-form answer is. A scene that fails to build is a fault
// of the case, not of the user: it aborts with the reason.
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "dem/simulation.h"
#include "dem/validation/record.h"

namespace dem {

inline constexpr double kDegree = kPi / 180.0;

// One material "grain" (2830 kg/m^3, E = youngs, nu = 0.3, and the declared material
// properties given) and the given model.
std::unique_ptr<Simulation> Build(const std::string& model, std::vector<Wall> walls,
                                  std::vector<ParticleInit> particles, int steps_per_resolved = 10,
                                  double time_step = 0.0, bool force = false, int threads = 1,
                                  double youngs = 1e7,
                                  const std::map<std::string, double>& grain_properties = {});
void RunOrDie(Simulation& sim, int64_t steps);
ParticleInit Sphere(const Vec3& x, double radius, const Vec3& v = Vec3::Zero());
int IndexOf(const Simulation& sim, uint32_t id);

// ---- 1. normal impact: spheres meet head-on at 0.5 m/s each, no gravity -----------------
struct ImpactResult {
  double rebound_ratio, residual_overlap, max_overlap, contact_time, predicted_time;
};
// geometry: sphere_wall, equal_spheres or unequal_spheres (radii 5 and 2.5 mm). `gap`, the
// initial separation, sets where in a step the contact begins.
ImpactResult Impact(const std::string& normal_law, double e, const std::string& geometry,
                    int steps_per_resolved = 100, double gap = 1e-5);

// ---- 2. a 5 mm sphere on a floor under gravity tilted by `angle` ------------------------
// `model_tail` adds to a hysteretic_linear(e = 0.3) normal law. Returns the mean
// acceleration down the slope between 0.05 and 0.25 s; `travelled` the distance in it.
double SlopeAcceleration(const std::string& model_tail, double angle, bool locked,
                         double* travelled = nullptr);

// ---- 3. a 5 mm sphere rolling at 0.5 m/s on a plane until it stops ----------------------
// `rolling` is the rolling slot ("rolling=rolling_constant(mu_r=0.1)"); returns x at rest.
double RollingStopDistance(const std::string& rolling);
// rolling_stop_distance_<law> at mu_r = 0.1 against 7 v0^2 / (10 mu_r g), within 5 %: a
// law whose torque at steady rolling is mu_r R* F_n must stop there.
ValidationRecord RollingStopCheck(const std::string& law);

// ---- 4. two touching 2.5 mm spheres pulled apart by 0.95 and 1.05 x `analytic_pull` -----
// Records adhesion_<tag>_pull_<factor>x_parted: 0 expected below the pull, 1 above.
std::vector<ValidationRecord> AdhesionPull(const std::string& law, double analytic_pull,
                                           const std::string& tag,
                                           const std::map<std::string, double>& grain_properties = {});

}  // namespace dem
