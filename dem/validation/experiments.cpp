#include "dem/validation/experiments.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "absl/strings/str_format.h"

namespace dem {

ValidationRecord Check(std::string name, double expected, double measured, double tolerance,
                       std::string unit) {
  ValidationRecord r{std::move(name), expected, measured, tolerance, std::move(unit), false};
  r.pass = std::abs(measured - expected) <= tolerance;
  return r;
}

std::unique_ptr<Simulation> Build(const std::string& model, std::vector<Wall> walls,
                                  std::vector<ParticleInit> particles, int steps_per_resolved,
                                  double time_step, bool force, int threads, double youngs,
                                  const std::map<std::string, double>& grain_properties) {
  SimulationConfig config;
  config.materials = {{"grain", 2830.0, youngs, 0.3, grain_properties}};
  absl::StatusOr<ModelSpec> spec = ParseModelSpec(model);
  if (!spec.ok()) {
    std::fprintf(stderr, "validation model '%s': %s\n", model.c_str(), spec.status().ToString().c_str());
    std::abort();
  }
  config.model = *spec;
  config.walls = std::move(walls);
  config.steps_per_resolved_time = steps_per_resolved;
  config.time_step = time_step;
  config.force_time_step = force;
  config.threads = threads;
  absl::StatusOr<std::unique_ptr<Simulation>> sim = Simulation::Create(config, std::move(particles));
  if (!sim.ok()) {
    std::fprintf(stderr, "validation scene: %s\n", sim.status().ToString().c_str());
    std::abort();
  }
  return std::move(*sim);
}

void RunOrDie(Simulation& sim, int64_t steps) {
  if (absl::Status s = sim.Run(steps); !s.ok()) {
    std::fprintf(stderr, "validation run: %s\n", s.ToString().c_str());
    std::abort();
  }
}

ParticleInit Sphere(const Vec3& x, double radius, const Vec3& v) {
  ParticleInit p;
  p.position = x;
  p.radius = radius;
  p.velocity = v;
  return p;
}

int IndexOf(const Simulation& sim, uint32_t id) { return static_cast<int>(sim.particles().IndexOfId()[id]); }

// ---- 1. normal impact ------------------------------------------------------------------

// Sphere(s) meet head-on along x with no gravity; the force-overlap and force-time
// curves are read off the particle states each step.
ImpactResult Impact(const std::string& normal_law, double e, const std::string& geometry,
                    int steps_per_resolved, double gap) {
  const double r1 = 5e-3;
  const double r2 = geometry == "unequal_spheres" ? 2.5e-3 : 5e-3;
  const double v0 = 0.5;
  std::vector<ParticleInit> particles;
  std::vector<Wall> walls;
  particles.push_back(Sphere(Vec3(r1 + gap, 0, 0), r1, Vec3(-v0, 0, 0)));
  if (geometry == "sphere_wall") {
    walls.push_back(MakeRectangle("wall", Vec3(0, -0.02, -0.02), Vec3(0, 0.04, 0), Vec3(0, 0, 0.04), 0, 2, 2));
  } else {
    particles[0].position.x() = r1 + gap / 2;
    particles.push_back(Sphere(Vec3(-r2 - gap / 2, 0, 0), r2, Vec3(v0, 0, 0)));
  }
  auto sim = Build(absl::StrFormat("normal=%s(restitution=%g)", normal_law, e), walls, particles, steps_per_resolved);
  const double m1 = sim->particles().mass[0];
  const double m2 = geometry == "sphere_wall" ? 0.0 : sim->particles().mass[1];
  const double initial_relative = geometry == "sphere_wall" ? v0 : 2 * v0;
  auto overlap = [&] {
    const ParticleStore& p = sim->particles();
    const int a = IndexOf(*sim, 0);
    if (geometry == "sphere_wall") return r1 - p.position[a].x();
    const int b = IndexOf(*sim, 1);
    return r1 + r2 - (p.position[a].x() - p.position[b].x());
  };
  auto contact_force = [&] { return sim->particles().force[IndexOf(*sim, 0)].x(); };
  auto relative_speed = [&] {
    const ParticleStore& p = sim->particles();
    const double va = p.velocity[IndexOf(*sim, 0)].x();
    return geometry == "sphere_wall" ? va : va - p.velocity[IndexOf(*sim, 1)].x();
  };
  const double dt = sim->time_step().time_step;
  double previous_overlap = overlap(), previous_force = 0.0, older_force = 0.0;
  double previous_time = 0.0, older_overlap = 0.0, older_time = 0.0;
  double start = -1.0, end = -1.0, max_overlap = 0.0, residual = 0.0;
  for (int step = 0; step < 2000000 && end < 0.0; ++step) {
    RunOrDie(*sim, 1);
    const double s = overlap();
    const double f = contact_force();
    const double t = sim->time();
    if (start < 0.0 && s > 0.0) start = previous_time + dt * (0.0 - previous_overlap) / (s - previous_overlap);
    max_overlap = std::max(max_overlap, s);
    if (start >= 0.0 && f <= 0.0 && previous_force > 0.0) {
      // The unloading branch is straight in force-overlap and nearly so in force-time:
      // extrapolate the last two loaded states to zero force.
      residual = previous_overlap - previous_force * (previous_overlap - older_overlap) / (previous_force - older_force);
      end = previous_time - previous_force * (previous_time - older_time) / (previous_force - older_force);
    }
    older_force = previous_force;
    older_overlap = previous_overlap;
    older_time = previous_time;
    previous_force = f;
    previous_overlap = s;
    previous_time = t;
  }
  RunOrDie(*sim, 1000);
  const double reduced_mass = m2 > 0.0 ? m1 * m2 / (m1 + m2) : m1;
  const double k1 = 1e7 * 2 * r1, k2 = 1e7 * 2 * (m2 > 0.0 ? r2 : r1);
  const double knl = k1 * k2 / (k1 + k2);
  ImpactResult r;
  r.rebound_ratio = relative_speed() / initial_relative;
  r.residual_overlap = residual;
  r.max_overlap = max_overlap;
  r.contact_time = end - start;
  r.predicted_time = 0.5 * kPi * std::sqrt(reduced_mass / knl) * (1.0 + e);
  return r;
}

// ---- 2. friction on an incline -----------------------------------------------------------

// A particle on a flat mesh floor under gravity tilted by `angle` about y: the same as
// an incline. Returns the mean acceleration down the slope between 0.05 s and 0.25 s.
double SlopeAcceleration(const std::string& model_tail, double angle, bool locked,
                         double* travelled) {
  const double r = 5e-3;
  const double g = 9.81;
  // Start at the static overlap on the loading branch, so no normal bounce (which the
  // hysteretic law leaves undamped once on its elastic reloading line) unloads the contact.
  const double wall_stiffness = 1e7 * 2 * r / 2;  // E L in series with the wall's E L
  const double settled = SphereMass(r, 2830.0) * g * std::cos(angle) / wall_stiffness;
  ParticleInit p = Sphere(Vec3(0, 0, r - settled), r);
  p.rotation_locked = locked;
  std::vector<Wall> walls = {MakeRectangle("floor", Vec3(-1, -0.05, 0), Vec3(2, 0, 0), Vec3(0, 0.1, 0), 0, 8, 1)};
  auto sim = Build(absl::StrFormat("normal=hysteretic_linear(restitution=0.3) %s body=gravity(gx=%.17g,gz=%.17g)",
                                   model_tail, g * std::sin(angle), -g * std::cos(angle)),
                   walls, {p});
  const double dt = sim->time_step().time_step;
  RunOrDie(*sim, static_cast<int64_t>(std::llround(0.05 / dt)));
  const double v1 = sim->particles().velocity[0].x();
  const double x1 = sim->particles().position[0].x();
  const double t1 = sim->time();
  RunOrDie(*sim, static_cast<int64_t>(std::llround(0.2 / dt)));
  if (travelled) *travelled = sim->particles().position[0].x() - x1;
  return (sim->particles().velocity[0].x() - v1) / (sim->time() - t1);
}

// ---- 3. rolling resistance ---------------------------------------------------------------

double RollingStopDistance(const std::string& rolling) {
  const double r = 5e-3, v0 = 0.5;
  ParticleInit p = Sphere(Vec3(0, 0, r * 0.99996), r, Vec3(v0, 0, 0));
  p.angular_velocity = Vec3(0, v0 / r, 0);
  std::vector<Wall> walls = {MakePlane("floor", Vec3::Zero(), Vec3::UnitZ(), 0)};
  auto sim = Build("normal=hysteretic_linear(restitution=0.3) tangential=coulomb_spring(mu_s=0.5) " +
                       rolling + " body=gravity",
                   walls, {p});
  const double dt = sim->time_step().time_step;
  const int64_t chunk = static_cast<int64_t>(0.01 / dt);
  double last = 0.0;
  for (int k = 0; k < 400; ++k) {
    RunOrDie(*sim, chunk);
    const double x = sim->particles().position[0].x();
    if (k > 5 && std::abs(x - last) < 1e-7) break;
    last = x;
  }
  return sim->particles().position[0].x();
}

ValidationRecord RollingStopCheck(const std::string& law) {
  const double mu_r = 0.1, v0 = 0.5, g = 9.81;
  // Rolling at v0 against a constant torque mu_r r m g: (m + I/r^2) a = mu_r m g.
  const double expected = 7.0 * v0 * v0 / (10.0 * mu_r * g);
  return Check(absl::StrFormat("rolling_stop_distance_%s", law), expected,
               RollingStopDistance(absl::StrFormat("rolling=%s(mu_r=%g)", law, mu_r)),
               0.05 * expected, "m");
}

// ---- 4. adhesion -------------------------------------------------------------------------

std::vector<ValidationRecord> AdhesionPull(const std::string& law, double analytic_pull,
                                           const std::string& tag,
                                           const std::map<std::string, double>& grain_properties) {
  std::vector<ValidationRecord> out;
  const double r = 2.5e-3;
  for (double factor : {0.95, 1.05}) {
    // Touching (a bridge forms at contact), pulled apart by opposite loads.
    const double touch = 1e-9;
    std::vector<ParticleInit> particles = {Sphere(Vec3(r - touch, 0, 0), r), Sphere(Vec3(-r + touch, 0, 0), r)};
    auto sim = Build("normal=hysteretic_linear(restitution=0.3) " + law, {}, particles, 10, 0.0,
                     false, 1, 1e7, grain_properties);
    ParticleStore& p = sim->mutable_particles();
    for (size_t k = 0; k < p.size(); ++k) {
      p.external_force[k] = Vec3(p.position[k].x() > 0 ? factor * analytic_pull : -factor * analytic_pull, 0, 0);
    }
    RunOrDie(*sim, static_cast<int64_t>(0.4 / sim->time_step().time_step));
    const ParticleStore& q = sim->particles();
    const double gap = std::abs(q.position[0].x() - q.position[1].x()) - 2 * r;
    const bool parted = gap > 2 * r;  // beyond every range of the laws tested
    out.push_back(Check(absl::StrFormat("adhesion_%s_pull_%.2fx_parted", tag, factor), factor > 1.0 ? 1.0 : 0.0,
                        parted ? 1.0 : 0.0, 0.0, "bool"));
  }
  return out;
}

}  // namespace dem
