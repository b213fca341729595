#include <algorithm>
#include <cmath>
#include <cstring>
#include <random>

#include <tbb/global_control.h>

#include "absl/strings/str_format.h"
#include "dem/benchmark_law.h"
#include "dem/io/liggghts_data.h"
#include "dem/simulation.h"
#include "dem/validation/validation.h"
#include "spdlog/spdlog.h"

#ifndef CROSSCUT_DATA_DIR
#define CROSSCUT_DATA_DIR "data"
#endif

namespace dem {

ValidationRecord Check(std::string name, double expected, double measured, double tolerance,
                       std::string unit) {
  ValidationRecord r{std::move(name), expected, measured, tolerance, std::move(unit), false};
  r.pass = std::abs(measured - expected) <= tolerance;
  return r;
}

namespace {

constexpr double kDegree = kPi / 180.0;

std::unique_ptr<Simulation> Build(const std::string& model, std::vector<Wall> walls,
                                  std::vector<ParticleInit> particles, int steps_per_resolved = 10,
                                  double time_step = 0.0, bool force = false, int threads = 1,
                                  double youngs = 1e7) {
  SimulationConfig config;
  config.materials = {{"grain", 2830.0, youngs, 0.3}};
  absl::StatusOr<ModelSpec> spec = ParseModelSpec(model);
  if (!spec.ok()) {
    spdlog::error("validation model '{}': {}", model, spec.status().ToString());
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
    spdlog::error("validation scene: {}", sim.status().ToString());
    std::abort();
  }
  return std::move(*sim);
}

void RunOrDie(Simulation& sim, int64_t steps) {
  if (absl::Status s = sim.Run(steps); !s.ok()) {
    spdlog::error("validation run: {}", s.ToString());
    std::abort();
  }
}

ParticleInit Sphere(const Vec3& x, double radius, const Vec3& v = Vec3::Zero()) {
  ParticleInit p;
  p.position = x;
  p.radius = radius;
  p.velocity = v;
  return p;
}

int IndexOf(const Simulation& sim, uint32_t id) { return static_cast<int>(sim.particles().IndexOfId()[id]); }

// ---- 1. normal impact ------------------------------------------------------------------

struct ImpactResult {
  double rebound_ratio, residual_overlap, max_overlap, contact_time, predicted_time;
};

// Sphere(s) meet head-on along x with no gravity; the force-overlap and force-time
// curves are read off the particle states each step.
ImpactResult Impact(const std::string& normal_law, double e, const std::string& geometry,
                    int steps_per_resolved = 100) {
  const double r1 = 5e-3;
  const double r2 = geometry == "unequal_spheres" ? 2.5e-3 : 5e-3;
  const double v0 = 0.5;
  std::vector<ParticleInit> particles;
  std::vector<Wall> walls;
  const double gap = 1e-5;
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

std::vector<ValidationRecord> RestitutionHysteretic() {
  std::vector<ValidationRecord> out;
  for (const char* geometry : {"sphere_wall", "equal_spheres", "unequal_spheres"}) {
    for (double e : {0.1, 0.3, 0.5, 0.9}) {
      const ImpactResult r = Impact("hysteretic_linear", e, geometry);
      const std::string tag = absl::StrFormat("%s_e%g", geometry, e);
      out.push_back(Check("restitution_rebound_ratio_" + tag, e, r.rebound_ratio, 0.01 * e, "-"));
      out.push_back(Check("restitution_residual_overlap_" + tag, (1 - e * e) * r.max_overlap,
                          r.residual_overlap, 0.01 * (1 - e * e) * r.max_overlap, "m"));
      out.push_back(Check("restitution_contact_time_" + tag, r.predicted_time, r.contact_time,
                          0.02 * r.predicted_time, "s"));
    }
  }
  return out;
}

std::vector<ValidationRecord> RestitutionLinearDashpot() {
  std::vector<ValidationRecord> out;
  for (double e : {0.3, 0.9}) {
    // An unclamped damped linear spring rebounds at exactly e; the law's default
    // (damping_velocity=force_level) keeps it within 1 % at the default step, N = 10.
    const ImpactResult r = Impact("linear_dashpot", e, "sphere_wall", 10);
    out.push_back(Check(absl::StrFormat("restitution_linear_dashpot_rebound_ratio_e%g", e), e,
                        r.rebound_ratio, 0.01 * e, "-"));
  }
  return out;
}

// ---- 2. friction on an incline -----------------------------------------------------------

// A particle on a flat mesh floor under gravity tilted by `angle` about y: the same as
// an incline. Returns the mean acceleration down the slope between 0.05 s and 0.25 s.
double SlopeAcceleration(const std::string& model_tail, double angle, bool locked,
                         double* travelled = nullptr) {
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

std::vector<ValidationRecord> InclineFriction() {
  const double mu = 0.5, g = 9.81;
  std::vector<ValidationRecord> out;
  const std::string friction = absl::StrFormat("tangential=coulomb_spring(mu_s=%g)", mu);
  for (double degrees : {35.0, 45.0}) {
    const double b = degrees * kDegree;
    const double expected = g * (std::sin(b) - mu * std::cos(b));
    out.push_back(Check(absl::StrFormat("incline_slide_acceleration_%gdeg", degrees), expected,
                        SlopeAcceleration(friction, b, true), 0.02 * expected, "m/s^2"));
  }
  double travelled = 0.0;
  SlopeAcceleration(friction, 20.0 * kDegree, true, &travelled);
  out.push_back(Check("incline_stick_displacement_20deg", 0.0, travelled, 1e-5, "m"));
  // A free sphere rolls without slipping when tan b < 7/2 mu: a = 5/7 g sin b.
  const double b = 20.0 * kDegree;
  const double rolling = 5.0 / 7.0 * g * std::sin(b);
  out.push_back(Check("incline_roll_acceleration_20deg", rolling, SlopeAcceleration(friction, b, false),
                      0.02 * rolling, "m/s^2"));
  return out;
}

// ---- 3. rolling resistance ---------------------------------------------------------------

std::vector<ValidationRecord> RollingSlope() {
  const double mu_r = 0.2, g = 9.81;
  std::vector<ValidationRecord> out;
  const std::string tail = absl::StrFormat("tangential=coulomb_spring(mu_s=1) rolling=rolling_epsd(mu_r=%g)", mu_r);
  double travelled = 0.0;
  SlopeAcceleration(tail, std::atan(0.9 * mu_r), false, &travelled);
  out.push_back(Check("rolling_epsd_rests_below_tan_mu_r", 0.0, travelled, 1e-5, "m"));
  // Above the limit the capped torque mu_r r F_n brakes the roll: a = 5/7 g (sin b - mu_r cos b).
  const double b = std::atan(2.0 * mu_r);
  const double expected = 5.0 / 7.0 * g * (std::sin(b) - mu_r * std::cos(b));
  out.push_back(Check("rolling_epsd_rolls_above_tan_mu_r_acceleration", expected,
                      SlopeAcceleration(tail, b, false), 0.05 * expected, "m/s^2"));
  return out;
}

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

std::vector<ValidationRecord> RollingStop() {
  const double mu_r = 0.1, v0 = 0.5, g = 9.81;
  // Rolling at v0 against a constant torque mu_r r m g: (m + I/r^2) a = mu_r m g.
  const double expected = 7.0 * v0 * v0 / (10.0 * mu_r * g);
  std::vector<ValidationRecord> out;
  for (const char* law : {"rolling_constant", "rolling_epsd"}) {
    out.push_back(Check(absl::StrFormat("rolling_stop_distance_%s", law), expected,
                        RollingStopDistance(absl::StrFormat("rolling=%s(mu_r=%g)", law, mu_r)),
                        0.05 * expected, "m"));
  }
  return out;
}

// ---- 4. adhesion -------------------------------------------------------------------------

std::vector<ValidationRecord> AdhesionCeiling() {
  std::vector<ValidationRecord> out;
  const double r = 2.5e-3, g = 9.81, duration = 0.1;
  const double reach = 0.5 * 2 * r;  // adhesive distance: half the smallest diameter
  for (double f : {0.8, 1.2}) {
    std::vector<Wall> walls = {MakeRectangle("ceiling", Vec3(-0.02, -0.02, 0), Vec3(0.04, 0, 0), Vec3(0, 0.04, 0), 0)};
    auto sim = Build(absl::StrFormat("normal=hysteretic_linear(restitution=0.3) adhesion=adhesion_wall(f=%g) body=gravity", f),
                     walls, {Sphere(Vec3(0, 0, -r), r)});
    RunOrDie(*sim, static_cast<int64_t>(std::llround(duration / sim->time_step().time_step)));
    const double drop = -r - sim->particles().position[0].z();
    if (f > 1.0) {
      // Hangs: held against the ceiling, within a micrometre-scale elastic overlap.
      out.push_back(Check(absl::StrFormat("adhesion_ceiling_hangs_f%g_drop", f), 0.0, drop, 1e-4, "m"));
      continue;
    }
    // Falls: (1 - f) g while within the adhesive distance, then free fall.
    const double t_reach = std::sqrt(2 * reach / ((1 - f) * g));
    const double v_reach = (1 - f) * g * t_reach;
    const double t_free = duration - t_reach;
    const double expected = reach + v_reach * t_free + 0.5 * g * t_free * t_free;
    out.push_back(Check(absl::StrFormat("adhesion_ceiling_falls_f%g_drop", f), expected, drop, 0.02 * expected, "m"));
  }
  return out;
}

std::vector<ValidationRecord> AdhesionPull(const std::string& law, double analytic_pull,
                                           const std::string& tag) {
  std::vector<ValidationRecord> out;
  const double r = 2.5e-3;
  for (double factor : {0.95, 1.05}) {
    // Touching (a bridge forms at contact), pulled apart by opposite loads.
    const double touch = 1e-9;
    std::vector<ParticleInit> particles = {Sphere(Vec3(r - touch, 0, 0), r), Sphere(Vec3(-r + touch, 0, 0), r)};
    auto sim = Build("normal=hysteretic_linear(restitution=0.3) " + law, {}, particles);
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

std::vector<ValidationRecord> AdhesionPairs() {
  const double r = 2.5e-3;
  const double mass = SphereMass(r, 2830.0);
  const double f = 0.58;
  // No gravity here (the pull is the load): the weight f m g is taken at an explicit g.
  std::vector<ValidationRecord> out = AdhesionPull(
      absl::StrFormat("adhesion=adhesion_constant(f=%g,reference_acceleration=%g)", f, kStandardGravity),
      f * mass * kStandardGravity, "constant");
  // A liquid bridge holds with 2 pi R* gamma cos(theta) at contact.
  const double gamma = 0.072, theta = 0.349;
  const double bridge = 2.0 * kPi * (r / 2) * gamma * std::cos(theta);
  const auto more = AdhesionPull(absl::StrFormat("adhesion=capillary_bridge(surface_tension=%g,contact_angle=%g)", gamma, theta),
                                 bridge, "capillary_bridge");
  out.insert(out.end(), more.begin(), more.end());
  return out;
}

// ---- 5. energy ---------------------------------------------------------------------------

std::vector<ValidationRecord> EnergyConservation() {
  const double r = 2.5e-3;
  std::mt19937_64 rng(7);
  auto unit = [&] { return (rng() >> 11) * (1.0 / 9007199254740992.0); };
  std::vector<ParticleInit> particles;
  const double spacing = 2.4 * r;
  for (int k = 0; k < 1000; ++k) {
    const int ix = k % 10, iy = (k / 10) % 10, iz = k / 100;
    particles.push_back(Sphere(Vec3((ix + 0.7) * spacing, (iy + 0.7) * spacing, (iz + 0.7) * spacing), r,
                               Vec3(unit() - 0.5, unit() - 0.5, unit() - 0.5)));
  }
  const double side = 11 * spacing;
  std::vector<Wall> walls = {MakeBox("box", Vec3::Zero(), Vec3(side, side, side), 0, false)};
  // 20 steps per loading stage (40 per impact): velocity Verlet's error at each contact's
  // kinks in the force history is what accumulates.
  auto sim = Build("normal=hysteretic_linear(restitution=1) body=gravity", walls, particles, 20);
  sim->TrackElasticEnergy(true);
  RunOrDie(*sim, 1);
  const double e0 = sim->Energies().Total();
  double worst = 0.0;
  for (int k = 0; k < 100; ++k) {
    RunOrDie(*sim, 1000);
    worst = std::max(worst, std::abs(sim->Energies().Total() - e0) / e0);
  }
  return {Check("energy_drift_1000_particles_1e5_steps", 0.0, worst, 1e-4, "-")};
}

// ---- 6. air drag -------------------------------------------------------------------------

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

// ---- 7. conservation: no particle crosses a wall ------------------------------------------


std::vector<ValidationRecord> ConservationSettling() {
  absl::StatusOr<LiggghtsData> data = ReadLiggghtsData(std::string(CROSSCUT_DATA_DIR) + "/data.init20k");
  if (!data.ok()) {
    spdlog::error("{}", data.status().ToString());
    std::abort();
  }
  const Vec3 lo = data->box_min, hi(data->box_max.x(), data->box_max.y(), 0.3);
  std::vector<Wall> walls = {MakeBox("box", lo, hi, 0, true)};
  auto sim = Build(kLiggghtsBenchmarkLaw, walls, data->particles, 10, 1e-5, false, 0);
  int64_t crossings = 0;
  for (int k = 0; k < 30; ++k) {
    RunOrDie(*sim, 500);
    const ParticleStore& p = sim->particles();
    for (size_t i = 0; i < p.size(); ++i) {
      const Vec3& x = p.position[i];
      crossings += (x.array() < lo.array()).any() || (x.array() > hi.array()).any();
    }
  }
  return {Check("conservation_no_wall_crossing_20k_settling", 0.0, static_cast<double>(crossings), 0.0, "particles")};
}

// ---- 8. determinism across thread counts ---------------------------------------------------

std::vector<double> StateById(const Simulation& sim) {
  const ParticleStore& p = sim.particles();
  std::vector<double> state(p.size() * 9);
  for (size_t k = 0; k < p.size(); ++k) {
    double* s = state.data() + size_t{p.id[k]} * 9;
    for (int d = 0; d < 3; ++d) {
      s[d] = p.position[k][d];
      s[3 + d] = p.velocity[k][d];
      s[6 + d] = p.angular_velocity[k][d];
    }
  }
  return state;
}

std::vector<ValidationRecord> DeterminismThreads() {
  absl::StatusOr<LiggghtsData> data = ReadLiggghtsData(std::string(CROSSCUT_DATA_DIR) + "/data.init20k");
  if (!data.ok()) std::abort();
  // The benchmark fill collapsing for 0.04 s, with adhesion: impacts, list rebuilds with
  // history carried over, wall contacts and a re-sorted particle order.
  const std::string model = std::string(kLiggghtsBenchmarkLaw) + " adhesion=adhesion_constant(f=0.58)";
  // Let TBB run more threads than cores: 4 threads on this 2-core machine are 4 threads.
  tbb::global_control allow(tbb::global_control::max_allowed_parallelism, 4);
  std::vector<double> reference;
  std::vector<ValidationRecord> out;
  for (int threads : {1, 2, 4}) {
    std::vector<Wall> walls = {MakeBox("box", data->box_min, Vec3(0.3, 0.1, 0.3), 0, true)};
    auto sim = Build(model, walls, data->particles, 10, 1e-5, false, threads);
    RunOrDie(*sim, 4000);
    const std::vector<double> state = StateById(*sim);
    if (threads == 1) {
      reference = state;
      continue;
    }
    int64_t differing = 0;
    for (size_t k = 0; k < state.size(); ++k) differing += std::memcmp(&state[k], &reference[k], sizeof(double)) != 0;
    out.push_back(Check(absl::StrFormat("determinism_threads_%d_vs_1_differing_values", threads), 0.0,
                        static_cast<double>(differing), 0.0, "values"));
  }
  return out;
}

}  // namespace

const std::vector<ValidationCase>& ValidationCases() {
  static const std::vector<ValidationCase> cases = {
      {"restitution_hysteretic_linear", {"hysteretic_linear"}, RestitutionHysteretic},
      {"restitution_linear_dashpot", {"linear_dashpot"}, RestitutionLinearDashpot},
      {"incline_coulomb_spring", {"coulomb_spring", "gravity"}, InclineFriction},
      {"rolling_slope_epsd", {"rolling_epsd"}, RollingSlope},
      {"rolling_stop_distance", {"rolling_constant", "rolling_epsd"}, RollingStop},
      {"adhesion_wall_ceiling", {"adhesion_wall"}, AdhesionCeiling},
      {"adhesion_pair_pull", {"adhesion_constant", "capillary_bridge"}, AdhesionPairs},
      {"energy_conservation", {"hysteretic_linear", "gravity"}, EnergyConservation},
      {"drag_terminal_velocity", {"air_drag"}, DragTerminal},
      {"conservation_settling_20k", {"linear_dashpot", "coulomb_spring", "rolling_epsd"}, ConservationSettling},
      {"determinism_thread_counts", {"hysteretic_linear", "coulomb_spring", "rolling_epsd", "adhesion_constant"}, DeterminismThreads},
  };
  return cases;
}

}  // namespace dem
