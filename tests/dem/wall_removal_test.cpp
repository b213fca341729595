// A wall removed at a time (scene key walls[].remove_at).
#include <gtest/gtest.h>

#include <cmath>

#include "absl/strings/str_format.h"
#include "dem/scene/scene.h"

namespace dem {
namespace {

constexpr double kRadius = 5e-3, kMu = 0.5, kG = 9.81, kRelease = 0.2;

// A square pyramid of 14 touching spheres (3 x 3, 2 x 2, 1) on a trapdoor at z = 0, in
// explicit rows; `trapdoor` is the trapdoor's extra keys. The spheres cannot roll, so that
// the heap comes to rest (free spheres would roll apart on the floor).
std::string HeapScene(const std::string& normal_law, const std::string& trapdoor) {
  std::string rows;
  const double layer = std::sqrt(2.0) * kRadius;  // rise from one layer to the next
  for (int level = 0; level < 3; ++level) {
    const int side = 3 - level;
    for (int i = 0; i < side; ++i) {
      for (int j = 0; j < side; ++j) {
        rows += absl::StrFormat("      - [%.17g, %.17g, %.17g, %g]\n",
                                (2 * i - (side - 1)) * kRadius, (2 * j - (side - 1)) * kRadius,
                                kRadius + level * layer, kRadius);
      }
    }
  }
  return absl::StrFormat(R"(
materials: {ore: {}}
model: "normal=%s tangential=coulomb_spring(mu_s=%g) body=gravity"
duration: 1
walls:
  - {type: rectangle, name: trapdoor, origin: [-0.05, -0.05, 0], u: [0.1, 0, 0], v: [0, 0.1, 0], %s}
particles:
  - rotation_locked: true
    explicit:
%s)",
                         normal_law, kMu, trapdoor, rows);
}

// Largest, over the 0.05 s after the release and over the particles, of the speed in excess
// of free fall, |v| - g (t - T), against what the heap's own energy can give one particle.
// After the release no external force but uniform gravity acts, so in the frame falling
// with g the energy at T, kinetic plus the normal springs' E_el plus the tangential
// springs' (at most mu^2 E_el: |Ft| <= mu Fn, kt = kn), can only be shared out or lost:
// 1/2 m |v - g (t - T)|^2 <= E(T), so |v| <= g (t - T) + sqrt(2 E(T) / m).
struct Release {
  double worst_excess;  // m/s
  double allowance;     // sqrt(2 E(T) / m), m/s
};
Release RunRelease(const std::string& scene_text) {
  absl::StatusOr<Scene> scene = ParseScene(scene_text, "heap.yaml", ".");
  EXPECT_TRUE(scene.ok()) << scene.status();
  if (!scene.ok()) return {1e300, 0.0};
  scene->config.threads = 1;
  auto created = Simulation::Create(scene->config, scene->particles);
  EXPECT_TRUE(created.ok()) << created.status();
  Simulation& sim = **created;
  const double dt = sim.time_step().time_step;
  const int64_t before = static_cast<int64_t>(std::floor(kRelease / dt)) - 1;
  EXPECT_TRUE(sim.Run(before).ok());
  sim.TrackElasticEnergy(true);
  EXPECT_TRUE(sim.Run(1).ok());  // the last step before the release: its energies
  const EnergyReport e = sim.Energies();
  const double energy = e.translational + e.rotational + (1.0 + kMu * kMu) * e.elastic;
  const double mass = SphereMass(kRadius, 2830.0);
  Release out{0.0, std::sqrt(2.0 * energy / mass)};
  const double released = sim.time();
  EXPECT_LT(released, kRelease);
  EXPECT_GT(sim.contacts().particle_wall, 0);
  for (int64_t k = 0; k < static_cast<int64_t>(0.05 / dt); ++k) {
    EXPECT_TRUE(sim.Run(1).ok());
    const double free_fall = kG * (sim.time() - kRelease);
    for (const Vec3& v : sim.particles().velocity) {
      out.worst_excess = std::max(out.worst_excess, v.norm() - std::max(free_fall, 0.0));
    }
  }
  EXPECT_EQ(sim.contacts().particle_wall, 0);
  return out;
}

TEST(WallRemoval, ATrapdoorRemovedAtATimeReleasesAHeapWithNoParticleAboveItsFreeFallSpeed) {
  const Release r = RunRelease(
      HeapScene("linear_dashpot(restitution=0.3)", absl::StrFormat("remove_at: %g", kRelease)));
  EXPECT_LT(r.worst_excess, r.allowance);
  EXPECT_GT(r.allowance, 0.0);
}

}  // namespace
}  // namespace dem
