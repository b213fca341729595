// The step against the contact it resolves: how far the hysteretic law's restitution and
// contact time drift from their analytic values as the steps per resolved stage N fall.
#include <algorithm>
#include <cmath>
#include <cstdio>

#include "dem/simulation.h"
#include "dem/validation/experiments.h"
#include "gtest/gtest.h"

namespace dem {
namespace {

struct Drift {
  double worst_rebound = 0.0;  // largest |e_measured / e - 1| over the contact phases
  double mean_rebound = 0.0;   // its mean (signed): a bias a bulk flow would feel
  double worst_time = 0.0;     // largest |t_contact / t_exact - 1|
};

// Eight impacts whose contact begins at evenly spread points within a step (the approach
// speed is 1 m/s, a step at N >= 4 moves the pair less than 2 um).
Drift DriftOverPhases(const char* geometry, double e, int n) {
  Drift d;
  const int phases = 8;
  for (int i = 0; i < phases; ++i) {
    const ImpactResult r = Impact("hysteretic_linear", e, geometry, n, 1e-5 + 2e-6 * i / phases);
    const double rebound = r.rebound_ratio / e - 1.0;
    d.worst_rebound = std::max(d.worst_rebound, std::abs(rebound));
    d.mean_rebound += rebound / phases;
    d.worst_time = std::max(d.worst_time, std::abs(r.contact_time / r.predicted_time - 1.0));
  }
  return d;
}

// Velocity Verlet is second order: the error where the law switches branch (onset, the
// turn at the deepest overlap, parting) falls as 1/N^2. Measured worst case, over the
// three geometries, e = 0.1, 0.3, 0.9 and eight phases: 1.9 % at N = 4, 1.1 % at 5, 0.47 %
// at 8, 0.30 % at 10, 0.075 % at 20, i.e. 0.3 % (10/N)^2 (docs/physics.md "Time step").
// The bound 0.35 % (10/N)^2 fails a first-order error (it would exceed it at N = 20).
TEST(TimeStep, HystereticRestitutionConvergesAsTheSquareOfTheStep) {
  for (const char* geometry : {"sphere_wall", "equal_spheres", "unequal_spheres"}) {
    for (double e : {0.1, 0.3, 0.9}) {
      for (int n : {kMinStepsPerResolvedTime, 5, 8, 10, 20}) {
        SCOPED_TRACE(testing::Message() << geometry << " e=" << e << " N=" << n);
        const Drift d = DriftOverPhases(geometry, e, n);
        std::printf("%-15s e=%.1f N=%2d rebound worst %.3f %% mean %+.3f %%, time worst %.3f %%\n",
                    geometry, e, n, 100 * d.worst_rebound, 100 * d.mean_rebound,
                    100 * d.worst_time);
        const double bound = 0.0035 * (10.0 / n) * (10.0 / n);
        EXPECT_LT(d.worst_rebound, bound);
        EXPECT_LT(std::abs(d.mean_rebound), bound);
        EXPECT_LT(d.worst_time, 0.01);
      }
    }
  }
}

TEST(TimeStep, FewerStepsPerStageThanTheFloorAreRefused) {
  SimulationConfig config;
  config.materials = {{"grain", 2830.0, 1e7, 0.3}};
  config.model = *ParseModelSpec("normal=hysteretic_linear(restitution=0.3)");
  config.steps_per_resolved_time = kMinStepsPerResolvedTime - 1;
  ParticleInit p;
  p.radius = 1e-3;
  absl::StatusOr<std::unique_ptr<Simulation>> sim = Simulation::Create(config, {p});
  ASSERT_FALSE(sim.ok());
  EXPECT_EQ(sim.status().message(), "time step: steps_per_resolved_time=3 must be >= 4");
}

}  // namespace
}  // namespace dem
