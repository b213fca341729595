// linear_dashpot rebounds at its restitution e at the default time step, whatever the
// impact's phase within a step.
#include <gtest/gtest.h>

#include <cmath>

#include "absl/strings/str_format.h"
#include "dem/simulation.h"

namespace dem {
namespace {

// Head-on impact along x without gravity at relative speed 1 m/s; the contact starts a
// fraction `phase` of a step after a step (the gap closes in 3 + phase steps). Returns the
// ratio of the relative normal speeds after and before.
double ReboundRatio(double e, const std::string& geometry, double phase) {
  const double r1 = 5e-3, r2 = geometry == "2:1 spheres" ? 2.5e-3 : 5e-3, speed = 1.0;
  SimulationConfig config;
  config.materials = {{"grain", 2830.0, 1e7, 0.3}};
  config.model = *ParseModelSpec(absl::StrFormat("normal=linear_dashpot(restitution=%.17g)", e));
  config.threads = 1;
  const bool wall = geometry == "sphere on a wall";
  if (wall) config.walls = {MakePlane("wall", Vec3::Zero(), Vec3::UnitX(), 0)};
  // Created far apart to learn the default step, then placed.
  std::vector<ParticleInit> particles(wall ? 1 : 2);
  particles[0].radius = r1;
  particles[0].position = Vec3(1.0, 0, 0);
  if (!wall) {
    particles[1].radius = r2;
    particles[1].position = Vec3(-1.0, 0, 0);
  }
  const double dt = (*Simulation::Create(config, particles))->time_step().time_step;
  const double gap = speed * dt * (3.0 + phase);
  particles[0].position = Vec3(r1 + (wall ? gap : gap / 2), 0, 0);
  particles[0].velocity = Vec3(wall ? -speed : -speed / 2, 0, 0);
  if (!wall) {
    particles[1].position = Vec3(-r2 - gap / 2, 0, 0);
    particles[1].velocity = Vec3(speed / 2, 0, 0);
  }
  auto sim = Simulation::Create(config, particles);
  EXPECT_TRUE(sim.ok()) << sim.status();
  EXPECT_EQ((*sim)->time_step().time_step, dt);
  // Contact lasts about 15 steps at the default step; 400 are plenty to part.
  EXPECT_TRUE((*sim)->Run(400).ok());
  const ParticleStore& p = (*sim)->particles();
  double relative = 0.0;
  for (size_t k = 0; k < p.size(); ++k) relative += (p.id[k] == 0 ? 1.0 : -1.0) * p.velocity[k].x();
  EXPECT_EQ((*sim)->contacts().particle_particle + (*sim)->contacts().particle_wall, 0);
  return relative / speed;
}

// An unclamped linear spring-dashpot, m* s'' + gamma s' + k s = 0 with
// gamma = sqrt(4 m* k / (1 + (pi / ln e)^2)), rebounds at exp(-pi beta / omega_d) = e exactly
// (beta = gamma / 2 m*, omega_d = sqrt(k / m* - beta^2)); the integrator must keep that to
// 1 % at the default step, for an equal pair, a 2:1 pair (masses 8:1) and on a wall, at
// 10 phases of the impact within a step.
TEST(LinearDashpot, ReboundsAtItsRestitutionWithinOnePercentAtTheDefaultStepAtEveryPhase) {
  for (double e : {0.1, 0.45, 0.9}) {
    for (const char* geometry : {"equal spheres", "2:1 spheres", "sphere on a wall"}) {
      for (int k = 0; k < 10; ++k) {
        const double phase = (k + 0.5) / 10.0;
        EXPECT_NEAR(ReboundRatio(e, geometry, phase), e, 0.01 * e)
            << geometry << ", e=" << e << ", phase " << phase;
      }
    }
  }
}

}  // namespace
}  // namespace dem
