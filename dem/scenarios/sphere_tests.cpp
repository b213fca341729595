#include "dem/scenarios/sphere_tests.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <tuple>
#include <utility>

#include "absl/strings/str_format.h"
#include "dem/scenarios/parameter_fields.h"
#include "dem/simulation.h"

namespace dem::scenario {
namespace {

// A sphere test's parameters as bound: its own, and the ore and model of the run.
template <class Params>
struct BoundSphereTest {
  Params params;
  OreModel ore;
};

// The range a sphere test's parameter must lie in.
template <class Params>
struct Allowed {
  const char* name;
  double Params::*member;
  double lo, hi;
  const char* unit;
};

// Binds the run's parameters by name, checks each against its range, and the model.
template <class Params>
absl::StatusOr<BoundSphereTest<Params>> BindSphereTest(const ScenarioRun& run,
                                                       const std::vector<fields::Field<Params>>& fields,
                                                       const std::vector<Allowed<Params>>& allowed) {
  BoundSphereTest<Params> b;
  fields::BindOre(run, &b.ore);
  if (absl::Status s = fields::Apply(run, fields, b.params, &b.ore); !s.ok()) return s;
  for (const Allowed<Params>& a : allowed) {
    if (absl::Status s = CheckRange(a.name, b.params.*(a.member), a.lo, a.hi, a.unit); !s.ok())
      return s;
  }
  if (absl::StatusOr<BoundModel> bound = BindOreModel(b.ore); !bound.ok()) return bound.status();
  return b;
}

// The run's model, materials, threads and particle cap: what each sphere test simulates with.
absl::StatusOr<SimulationConfig> SphereConfig(const ScenarioRun& run, const OreModel& ore) {
  absl::StatusOr<BoundModel> bound = BindOreModel(ore);
  if (!bound.ok()) return bound.status();
  return ConfigFromModel(*bound, run.threads, run.max_particles);
}

// A sphere dropped on a steel plate: the shortest real DEM job (milliseconds), for
// smoke tests of the service and its throughput benchmark. Measures the rebound, and, for
// a sphere released spinning about a horizontal axis, the spin it leaves with: in a contact
// of a fraction of a millisecond a constant rolling torque (type A) acts at its cap from the
// first touch, an elastic-plastic one (type C) only as far as the rolling has wound it, so
// the two, alike in a steady roll, take different shares of the spin (docs/diagnose.md,
// "The rolling twins").
struct SphereDropParams {
  double diameter_mm = 10.0;
  double drop_height_m = 0.02;  // gap between the sphere's bottom and the plate
  double spin_rad_s = 0.0;      // about +y at the release
  double max_time_s = 1.0;
};

const std::vector<fields::Field<SphereDropParams>>& SphereDropFields() {
  using P = SphereDropParams;
  static const std::vector<fields::Field<P>> fields = {
      {"diameter_mm", "mm", "sphere diameter", &P::diameter_mm},
      {"drop_height_m", "m", "gap between the sphere and the plate", &P::drop_height_m},
      {"spin_rad_s", "rad/s", "spin about a horizontal axis (+y) at the release", &P::spin_rad_s},
      {"max_time_s", "s", "longest simulated time", &P::max_time_s},
  };
  return fields;
}

absl::StatusOr<BoundSphereTest<SphereDropParams>> BindSphereDrop(const ScenarioRun& run) {
  using P = SphereDropParams;
  return BindSphereTest<P>(run, SphereDropFields(),
                           {{"diameter_mm", &P::diameter_mm, 0.1, 1000.0, "mm"},
                            {"drop_height_m", &P::drop_height_m, 0.0, 10.0, "m"},
                            {"spin_rad_s", &P::spin_rad_s, 0.0, 1000.0, "rad/s"},
                            {"max_time_s", &P::max_time_s, 1e-3, 60.0, "s"}});
}

// One sphere of `radius` on a steel plate of half-width `half`, its centre at `height`: the
// drop's and the roll's set-up, with the run's model, threads and cap.
absl::StatusOr<std::unique_ptr<Simulation>> SphereOnPlate(const ScenarioRun& run,
                                                          const OreModel& ore, double radius,
                                                          double half, double height,
                                                          double spin = 0.0) {
  absl::StatusOr<SimulationConfig> made = SphereConfig(run, ore);
  if (!made.ok()) return made.status();
  SimulationConfig config = std::move(*made);
  config.walls.push_back(MakeRectangle("plate", Vec3(-half, -half, 0), Vec3(2 * half, 0, 0),
                                       Vec3(0, 2 * half, 0), kSteel));
  ParticleInit sphere;
  sphere.position = Vec3(0, 0, height);
  sphere.angular_velocity = Vec3(0, spin, 0);
  sphere.radius = radius;
  sphere.material = kOre;
  return Simulation::Create(config, {sphere});
}

// A one-sphere run's bookkeeping.
void OneSphereOutcome(const Simulation& sim, std::chrono::steady_clock::time_point start,
                      bool reached, ScenarioOutcome* out) {
  out->particles = 1;
  out->steps = sim.step_count();
  out->time_step_s = sim.time_step().time_step;
  out->simulated_time_s = sim.time();
  out->wall_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  out->static_reached = reached;
}


// A sphere set rolling on a steel plate: launched sliding at launch_speed_m_s with no spin,
// friction turns the slide into rolling at 5/7 of that speed whatever the friction (a
// textbook result); a rolling resistance then stops it. The rolling resistance's
// signature, as the drop is restitution's and drag's.
struct SphereRollParams {
  double diameter_mm = 10.0;
  double launch_speed_m_s = 0.5;
  double max_time_s = 3.0;  // after the launch
};

const std::vector<fields::Field<SphereRollParams>>& SphereRollFields() {
  using P = SphereRollParams;
  static const std::vector<fields::Field<P>> fields = {
      {"diameter_mm", "mm", "sphere diameter", &P::diameter_mm},
      {"launch_speed_m_s", "m/s", "speed given along the plate, no spin", &P::launch_speed_m_s},
      {"max_time_s", "s", "longest simulated time after the launch", &P::max_time_s},
  };
  return fields;
}

absl::StatusOr<BoundSphereTest<SphereRollParams>> BindSphereRoll(const ScenarioRun& run) {
  using P = SphereRollParams;
  return BindSphereTest<P>(run, SphereRollFields(),
                           {{"diameter_mm", &P::diameter_mm, 0.1, 1000.0, "mm"},
                            {"launch_speed_m_s", &P::launch_speed_m_s, 1e-3, 10.0, "m/s"},
                            {"max_time_s", &P::max_time_s, 1e-3, 60.0, "s"}});
}

// Two equal spheres collide head-on in free fall. Both fall alike, so in their own frame
// gravity drops out and the collision is the pair's alone: the one sphere test in which a
// particle-particle law acts (the drop and the roll see only the plate). They are launched
// toward each other, each at half the approach speed, from a gap of start_gap_diameters;
// the run ends when they are that far apart again, or at max_time_s. The gap starts beyond
// the adhesive ranges diagnose spans (at most a diameter), so the pull acts on the way in
// (contact_speed_m_s rises), in contact, and on the way out (separation_speed_m_s falls,
// to 0 for a pair that stays together).
struct SpherePairParams {
  double diameter_mm = 10.0;
  double approach_speed_m_s = 0.5;
  double start_gap_diameters = 1.2;
  double max_time_s = 1.0;
};

const std::vector<fields::Field<SpherePairParams>>& SpherePairFields() {
  using P = SpherePairParams;
  static const std::vector<fields::Field<P>> fields = {
      {"diameter_mm", "mm", "diameter of each sphere", &P::diameter_mm},
      {"approach_speed_m_s", "m/s", "relative speed at the launch, along the line of centres",
       &P::approach_speed_m_s},
      {"start_gap_diameters", "-", "surface gap at the launch, in diameters",
       &P::start_gap_diameters},
      {"max_time_s", "s", "longest simulated time", &P::max_time_s},
  };
  return fields;
}

absl::StatusOr<BoundSphereTest<SpherePairParams>> BindSpherePair(const ScenarioRun& run) {
  using P = SpherePairParams;
  return BindSphereTest<P>(run, SpherePairFields(),
                           {{"diameter_mm", &P::diameter_mm, 0.1, 1000.0, "mm"},
                            {"approach_speed_m_s", &P::approach_speed_m_s, 1e-3, 100.0, "m/s"},
                            {"start_gap_diameters", &P::start_gap_diameters, 0.01, 100.0, "-"},
                            {"max_time_s", &P::max_time_s, 1e-3, 60.0, "s"}});
}

absl::StatusOr<std::unique_ptr<Simulation>> SpheresApart(const ScenarioRun& run,
                                                         const OreModel& ore, double radius,
                                                         double gap, double speed) {
  absl::StatusOr<SimulationConfig> made = SphereConfig(run, ore);
  if (!made.ok()) return made.status();
  SimulationConfig config = std::move(*made);
  const double half = radius + 0.5 * gap;
  ParticleInit left, right;
  left.position = Vec3(-half, 0, 0);
  right.position = Vec3(half, 0, 0);
  left.velocity = Vec3(0.5 * speed, 0, 0);
  right.velocity = Vec3(-0.5 * speed, 0, 0);
  left.radius = right.radius = radius;
  left.material = right.material = kOre;
  return Simulation::Create(config, {left, right});
}

// The surface gap and the relative speed along the line of centres (> 0: parting). Both
// are symmetric in the two spheres, so the store's order (which the neighbour search may
// change) does not matter.
std::pair<double, double> PairGapAndSpeed(const ParticleStore& p, double radius) {
  const Vec3 between = p.position[1] - p.position[0];
  const double distance = between.norm();
  return {distance - 2.0 * radius, (p.velocity[1] - p.velocity[0]).dot(between / distance)};
}

}  // namespace

absl::StatusOr<ScenarioOutcome> RunSphereDrop(const ScenarioRun& run,
                                              const std::function<void(double)>& progress) {
  auto b = BindSphereDrop(run);
  if (!b.ok()) return b.status();
  const auto start = std::chrono::steady_clock::now();
  const double radius = 0.5e-3 * b->params.diameter_mm;
  absl::StatusOr<std::unique_ptr<Simulation>> created = SphereOnPlate(
      run, b->ore, radius, 10 * radius, radius + b->params.drop_height_m, b->params.spin_rad_s);
  if (!created.ok()) return created.status();
  Simulation& sim = **created;
  // Fall, touch, leave the plate, and stop at the rebound's apex (or at rest).
  const double drop_height = b->params.drop_height_m;
  bool touched = false, left = false;
  double apex = 0.0, impact_speed = 0.0, spin_at_leave = b->params.spin_rad_s;
  // Step by step: the contact lasts only some tens of steps, and the impact speed is the
  // one just before it.
  double previous_vz = 0.0;
  while (sim.time() < b->params.max_time_s) {
    if (absl::Status s = sim.Run(1); !s.ok()) return s;
    const double gap = sim.particles().position[0].z() - radius;
    const double vz = sim.particles().velocity[0].z();
    if (!touched && gap <= 0.0) {
      touched = true;
      impact_speed = -previous_vz;
    }
    previous_vz = vz;
    if (touched && !left && gap > 0.0 && vz > 0.0) {
      left = true;
      spin_at_leave = sim.particles().angular_velocity[0].y();
    }
    if (left) {
      apex = std::max(apex, gap);
      if (vz <= 0.0) break;
    }
    if (sim.step_count() % 256 == 0) {
      if (progress) progress(std::min(0.99, sim.time() / b->params.max_time_s));
      if (run.stop.stop_requested()) {
        return absl::CancelledError(
            absl::StrFormat("sphere_drop: stopped at t=%g s (asked to stop)", sim.time()));
      }
    }
  }
  ScenarioOutcome out;
  out.observables["impact_speed_m_s"] = impact_speed;
  out.observables["rebound_height_m"] = apex;
  out.observables["rebound_ratio"] = drop_height > 0.0 ? apex / drop_height : 0.0;
  out.observables["restitution"] = drop_height > 0.0 ? std::sqrt(apex / drop_height) : 0.0;
  out.observables["rebound_spin_rad_s"] = spin_at_leave;
  OneSphereOutcome(sim, start, left, &out);
  if (progress) progress(1.0);
  return out;
}

// The sphere settles on the plate (0.05 s), is launched along x and runs until it is at
// rest or max_time_s has passed.
absl::StatusOr<ScenarioOutcome> RunSphereRoll(const ScenarioRun& run,
                                              const std::function<void(double)>& progress) {
  auto b = BindSphereRoll(run);
  if (!b.ok()) return b.status();
  const auto start = std::chrono::steady_clock::now();
  const double radius = 0.5e-3 * b->params.diameter_mm, v0 = b->params.launch_speed_m_s;
  // Long enough for any roll it may make: 60 s at the launch speed.
  absl::StatusOr<std::unique_ptr<Simulation>> created =
      SphereOnPlate(run, b->ore, radius, std::max(1.0, 60.0 * v0), radius);
  if (!created.ok()) return created.status();
  Simulation& sim = **created;
  if (absl::Status s = sim.Run(static_cast<int64_t>(0.05 / sim.time_step().time_step)); !s.ok())
    return s;
  ParticleStore& p = sim.mutable_particles();
  p.velocity[0] = Vec3(v0, 0, 0);
  p.angular_velocity[0] = Vec3::Zero();
  const double launched_at = sim.time(), x0 = p.position[0].x();
  double rolling_speed = std::nan("");
  bool stopped = false;
  while (sim.time() - launched_at < b->params.max_time_s) {
    if (absl::Status s = sim.Run(1); !s.ok()) return s;
    const double vx = sim.particles().velocity[0].x();
    // The contact point's slip, v - R w_y (rolling along +x spins about +y).
    const double slip = vx - radius * sim.particles().angular_velocity[0].y();
    if (std::isnan(rolling_speed) && std::abs(slip) < 1e-3 * v0) rolling_speed = vx;
    if (!std::isnan(rolling_speed) && sim.particles().velocity[0].norm() < 1e-4 * v0) {
      stopped = true;
      break;
    }
    if (sim.step_count() % 256 == 0) {
      if (progress) progress(std::min(0.99, (sim.time() - launched_at) / b->params.max_time_s));
      if (run.stop.stop_requested()) {
        return absl::CancelledError(
            absl::StrFormat("sphere_roll: stopped at t=%g s (asked to stop)", sim.time()));
      }
    }
  }
  ScenarioOutcome out;
  out.observables["rolling_speed_m_s"] = rolling_speed;
  out.observables["roll_distance_m"] = sim.particles().position[0].x() - x0;
  out.observables["roll_time_s"] = sim.time() - launched_at;
  OneSphereOutcome(sim, start, stopped, &out);
  if (progress) progress(1.0);
  return out;
}

absl::StatusOr<ScenarioOutcome> RunSpherePair(const ScenarioRun& run,
                                              const std::function<void(double)>& progress) {
  auto b = BindSpherePair(run);
  if (!b.ok()) return b.status();
  const auto start = std::chrono::steady_clock::now();
  const double radius = 0.5e-3 * b->params.diameter_mm;
  const double start_gap = b->params.start_gap_diameters * 2.0 * radius;
  absl::StatusOr<std::unique_ptr<Simulation>> created =
      SpheresApart(run, b->ore, radius, start_gap, b->params.approach_speed_m_s);
  if (!created.ok()) return created.status();
  Simulation& sim = **created;
  bool touched = false, released = false, parted = false;
  double contact_speed = 0.0, previous_speed = 0.0, contact_time = 0.0;
  auto [gap, speed] = PairGapAndSpeed(sim.particles(), radius);
  while (sim.time() < b->params.max_time_s) {
    if (absl::Status s = sim.Run(1); !s.ok()) return s;
    std::tie(gap, speed) = PairGapAndSpeed(sim.particles(), radius);
    if (!touched && gap <= 0.0) {
      touched = true;
      contact_speed = -previous_speed;  // the speed just before the touch
    }
    previous_speed = speed;
    if (touched && !released) {  // the first contact's duration
      if (gap <= 0.0) contact_time += sim.time_step().time_step;
      else released = true;
    }
    if (touched && gap >= start_gap) {
      parted = true;
      break;
    }
    if (sim.step_count() % 256 == 0) {
      if (progress) progress(std::min(0.99, sim.time() / b->params.max_time_s));
      if (run.stop.stop_requested()) {
        return absl::CancelledError(
            absl::StrFormat("sphere_pair: stopped at t=%g s (asked to stop)", sim.time()));
      }
    }
  }
  ScenarioOutcome out;
  // A pair that stays together has no parting speed (what is left is its oscillation).
  const double separation_speed = parted ? speed : 0.0;
  out.observables["contact_speed_m_s"] = contact_speed;
  out.observables["separation_speed_m_s"] = separation_speed;
  out.observables["pair_restitution"] = contact_speed > 0.0 ? separation_speed / contact_speed : 0.0;
  out.observables["contact_time_s"] = contact_time;
  OneSphereOutcome(sim, start, parted, &out);
  out.particles = 2;
  if (progress) progress(1.0);
  return out;
}

std::vector<std::string> SphereDropObservables(const std::string&) {
  return {"impact_speed_m_s", "rebound_height_m", "rebound_ratio", "rebound_spin_rad_s",
          "restitution"};
}

std::vector<ScenarioParameter> SphereDropParameters(const std::string& scenario) {
  return fields::Describe(SphereDropFields(), scenario);
}

std::vector<std::string> SphereRollObservables(const std::string&) {
  return {"roll_distance_m", "roll_time_s", "rolling_speed_m_s"};
}

std::vector<ScenarioParameter> SphereRollParameters(const std::string& scenario) {
  return fields::Describe(SphereRollFields(), scenario);
}

std::vector<std::string> SpherePairObservables(const std::string&) {
  return {"contact_speed_m_s", "contact_time_s", "pair_restitution", "separation_speed_m_s"};
}

std::vector<ScenarioParameter> SpherePairParameters(const std::string& scenario) {
  return fields::Describe(SpherePairFields(), scenario);
}

absl::Status CheckSphereDrop(const ScenarioRun& run) { return BindSphereDrop(run).status(); }
absl::Status CheckSphereRoll(const ScenarioRun& run) { return BindSphereRoll(run).status(); }
absl::Status CheckSpherePair(const ScenarioRun& run) { return BindSpherePair(run).status(); }

}  // namespace dem::scenario
