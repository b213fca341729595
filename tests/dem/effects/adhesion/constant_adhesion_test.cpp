// adhesion_constant and adhesion_wall pull with f m g, g the model's gravity (or an explicit
// reference_acceleration): checked against the hand-computed motion of a sphere under a
// ceiling and the pull that parts two spheres.
#include <gtest/gtest.h>

#include <cmath>

#include "absl/strings/str_format.h"
#include "dem/simulation.h"

namespace dem {
namespace {

constexpr double kRadius = 2.5e-3;

SimulationConfig Config(const std::string& model, std::vector<Wall> walls = {}) {
  SimulationConfig config;
  config.materials = {{"grain", 2830.0, 1e7, 0.3}};
  absl::StatusOr<ModelSpec> spec = ParseModelSpec(model);
  EXPECT_TRUE(spec.ok()) << spec.status();
  if (spec.ok()) config.model = *spec;
  config.walls = std::move(walls);
  config.threads = 1;
  return config;
}

ParticleInit Sphere(const Vec3& x) {
  ParticleInit p;
  p.position = x;
  p.radius = kRadius;
  return p;
}

Wall Ceiling() {
  return MakeRectangle("ceiling", Vec3(-0.02, -0.02, 0), Vec3(0.04, 0, 0), Vec3(0, 0.04, 0), 0);
}

// How far a sphere touching the ceiling's underside at t = 0 has dropped after `duration`.
absl::StatusOr<double> CeilingDrop(const std::string& model, double duration) {
  absl::StatusOr<std::unique_ptr<Simulation>> sim =
      Simulation::Create(Config(model, {Ceiling()}), {Sphere(Vec3(0, 0, -kRadius))});
  if (!sim.ok()) return sim.status();
  const int64_t steps = std::llround(duration / (*sim)->time_step().time_step);
  if (absl::Status s = (*sim)->Run(steps); !s.ok()) return s;
  return -kRadius - (*sim)->particles().position[0].z();
}

// Under gravity g the ceiling holds the sphere iff f > 1, whatever g is: the attraction is
// f m g. When it does not, the sphere sinks at (1 - f) g through the adhesive distance
// D = 0.5 d, then falls freely: drop = D + v_D t_free + g t_free^2 / 2, with
// t_D = sqrt(2 D / ((1 - f) g)), v_D = (1 - f) g t_D and t_free = T - t_D.
TEST(AdhesionWall, HoldsASphereUnderACeilingIffFExceedsOneAtTheScenesGravity) {
  const double duration = 0.1, reach = 0.5 * 2 * kRadius;
  for (double g : {5.0, 20.0}) {
    for (double f : {0.8, 1.2}) {
      const std::string model = absl::StrFormat(
          "normal=hysteretic_linear(restitution=0.3) adhesion=adhesion_wall(f=%g) "
          "body=gravity(gz=%g)",
          f, -g);
      absl::StatusOr<double> drop = CeilingDrop(model, duration);
      ASSERT_TRUE(drop.ok()) << drop.status();
      if (f > 1.0) {
        // Held, within the elastic overlap (micrometres).
        EXPECT_NEAR(*drop, 0.0, 1e-5) << "g=" << g << " f=" << f;
        continue;
      }
      const double t_reach = std::sqrt(2 * reach / ((1 - f) * g));
      const double t_free = duration - t_reach;
      const double expected = reach + (1 - f) * g * t_reach * t_free + 0.5 * g * t_free * t_free;
      EXPECT_NEAR(*drop, expected, 0.01 * expected) << "g=" << g << " f=" << f;
    }
  }
}

// Without gravity a weight needs an explicit g: a model with no gravity effect, or a zero
// one, is refused; with reference_acceleration = g_ref a sphere 1 mm below the ceiling
// (inside the 2.5 mm adhesive distance) rises at f g_ref: after T, by f g_ref T^2 / 2.
// With f = 0 it stays.
TEST(AdhesionWall, WithoutGravityNeedsAReferenceAccelerationAndThenPullsAtIt) {
  for (const char* body : {"", " body=gravity(gz=0)"}) {
    absl::StatusOr<std::unique_ptr<Simulation>> refused = Simulation::Create(
        Config(absl::StrFormat("normal=hysteretic_linear(restitution=0.3) adhesion=adhesion_wall(f=0.5)%s", body),
               {Ceiling()}),
        {Sphere(Vec3(0, 0, -kRadius))});
    ASSERT_FALSE(refused.ok()) << "body:" << body;
    EXPECT_NE(std::string(refused.status().message())
                  .find("adhesion_wall: reference_acceleration=0 (the model's gravity) must be > 0"),
              std::string::npos)
        << refused.status();
  }
  const double g_ref = 9.81, gap = 1e-3, duration = 0.015;
  for (double f : {0.0, 0.5}) {
    absl::StatusOr<std::unique_ptr<Simulation>> sim = Simulation::Create(
        Config(absl::StrFormat("normal=hysteretic_linear(restitution=0.3) "
                               "adhesion=adhesion_wall(f=%g,reference_acceleration=%g)",
                               f, g_ref),
               {Ceiling()}),
        {Sphere(Vec3(0, 0, -kRadius - gap))});
    ASSERT_TRUE(sim.ok()) << sim.status();
    ASSERT_TRUE((*sim)->Run(std::llround(duration / (*sim)->time_step().time_step)).ok());
    const double rise = (*sim)->particles().position[0].z() - (-kRadius - gap);
    EXPECT_NEAR(rise, 0.5 * f * g_ref * (*sim)->time() * (*sim)->time(), 1e-9) << "f=" << f;
  }
}

// Two touching spheres pulled apart along x by opposite loads F, under gravity g along z
// (which moves both alike): the pair holds iff F < f m g, m the mass of one sphere.
TEST(AdhesionConstant, HoldsAPairAgainstAPullBelowFTimesTheScenesWeight) {
  const double f = 0.58, g = 20.0;
  const double weight = SphereMass(kRadius, 2830.0) * g;
  for (double factor : {0.95, 1.05}) {
    const double touch = 1e-9;
    absl::StatusOr<std::unique_ptr<Simulation>> sim = Simulation::Create(
        Config(absl::StrFormat("normal=hysteretic_linear(restitution=0.3) "
                               "adhesion=adhesion_constant(f=%g) body=gravity(gz=%g)",
                               f, -g)),
        {Sphere(Vec3(kRadius - touch, 0, 0)), Sphere(Vec3(-kRadius + touch, 0, 0))});
    ASSERT_TRUE(sim.ok()) << sim.status();
    ParticleStore& p = (*sim)->mutable_particles();
    for (size_t k = 0; k < p.size(); ++k) {
      p.external_force[k] = Vec3(p.position[k].x() > 0 ? 1.0 : -1.0, 0, 0) * factor * f * weight;
    }
    ASSERT_TRUE((*sim)->Run(std::llround(0.1 / (*sim)->time_step().time_step)).ok());
    const double gap = std::abs(p.position[0].x() - p.position[1].x()) - 2 * kRadius;
    if (factor < 1.0) {
      EXPECT_LT(gap, 0.0) << "a pull of " << factor << " f m g parted the pair";
    } else {
      EXPECT_GT(gap, 0.5 * 2 * kRadius) << "a pull of " << factor << " f m g did not part it";
    }
  }
}

}  // namespace
}  // namespace dem
