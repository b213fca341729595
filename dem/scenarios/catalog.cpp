#include "dem/scenarios/catalog.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "absl/strings/str_format.h"
#include "dem/model_spec.h"
#include "dem/scenarios/cutter.h"
#include "dem/scenarios/lab_tests.h"
#include "dem/simulation.h"

#ifndef CROSSCUT_KERNEL_VERSION
#define CROSSCUT_KERNEL_VERSION "unknown"
#endif

namespace dem::scenario {
namespace {

// A named parameter bound to a field of the scenario's parameter struct.
template <typename Params>
struct Field {
  const char* name;
  const char* unit;
  const char* help;
  double Params::*member;
  const char* only_for = nullptr;  // the one scenario it applies to (an apparatus); null: all
};

// Whether a field applies to `scenario`.
bool AppliesTo(const char* only_for, const std::string& scenario) {
  return only_for == nullptr || scenario == only_for;
}

// An ore or model parameter: a plain value, or a shortcut into the model spec that is
// unset (the spec's own value) until a job gives it.
struct OreField {
  const char* name;
  const char* unit;
  const char* help;
  double OreModel::*member = nullptr;
  std::optional<double> OreModel::*shortcut = nullptr;
  const char* only_for = nullptr;  // belt_friction: the cutter's belt only
};

// The ore and model parameters every particle scenario takes. The three calibrated
// parameters default to "as in the model spec" (the paper's Solution 2).
const std::vector<OreField>& OreFields() {
  static const std::vector<OreField> fields = {
      {"rolling_friction", "-", "rolling.mu_r (unset: the model's; paper: 0.69)", nullptr,
       &OreModel::rolling_friction},
      {"sliding_friction", "-", "tangential.mu_s (unset: the model's; paper: 0.90)", nullptr,
       &OreModel::sliding_friction},
      {"attractive_force", "-",
       "adhesion f, weights of the lighter particle (unset: the model's; paper: 0.58)", nullptr,
       &OreModel::attractive_force},
      {"density_kg_m3", "kg/m^3", "particle density", &OreModel::density},
      {"particle_youngs_pa", "Pa", "particle Young's modulus", &OreModel::particle_youngs},
      {"wall_youngs_pa", "Pa", "wall Young's modulus", &OreModel::wall_youngs},
      {"belt_friction", "-", "particle-belt sliding friction", &OreModel::belt_friction, nullptr,
       "cutter"},
      {"wall_friction", "-", "particle-steel sliding friction", &OreModel::wall_friction},
  };
  return fields;
}

const std::vector<Field<CutterParams>>& CutterFields() {
  using P = CutterParams;
  static const std::vector<Field<P>> fields = {
      {"aperture_mm", "mm", "cutter aperture A", &P::aperture_mm},
      {"edge_angle_deg", "deg", "lips' outer faces against the horizontal", &P::edge_angle_deg},
      {"cutter_angle_deg", "deg", "inclined bottom against the horizontal", &P::cutter_angle_deg},
      {"velocity_cm_s", "cm/s", "cutter speed Vmax", &P::velocity_cm_s},
      {"feed_t_h", "t/h", "solids feed rate of the plant stream", &P::feed_t_h},
      {"belt_speed_m_s", "m/s", "belt speed (assumption)", &P::belt_speed_m_s},
      {"stream_width_m", "m", "load width on the belt (assumption)", &P::stream_width_m},
      {"drop_height_m", "m", "belt surface above the lip plane (assumption)", &P::drop_height_m},
      {"flap_distance_m", "m", "belt head to the flap's top edge", &P::flap_distance_m},
      {"flap_angle_deg", "deg", "flap against the horizontal", &P::flap_angle_deg},
      {"flap_length_m", "m", "flap plate length", &P::flap_length_m},
      {"cutter_depth_m", "m", "lip plane to the bottom's high end", &P::cutter_depth_m},
      {"lip_face_length_m", "m", "slant length of each lip's outer face", &P::lip_face_length_m},
      {"cutter_margin_m", "m", "cutter length beyond the stream at each end", &P::cutter_margin_m},
      {"outlet_height_m", "m", "outlet under the low end wall (0 = preset)", &P::outlet_height_m},
      {"acceleration_m_s2", "m/s^2", "cutter start and stop", &P::acceleration_m_s2},
      {"drain_time_s", "s", "longest wait for the sample to drain (0 = preset)", &P::drain_time_s},
      {"simulated_width_m", "m", "simulated stream width (0 = preset)", &P::simulated_width_m},
      {"particle_scale", "-", "diameters and aperture times this (0 = preset)", &P::particle_scale},
  };
  return fields;
}

const std::vector<Field<LabTestParams>>& LabTestFields() {
  using P = LabTestParams;
  static const std::vector<Field<P>> fields = {
      {"cylinder_diameter_m", "m", "lifting cylinder inner diameter", &P::cylinder_diameter_m, "lifting_cylinder"},
      {"cylinder_height_m", "m", "lifting cylinder height", &P::cylinder_height_m, "lifting_cylinder"},
      {"lift_speed_m_s", "m/s", "cylinder lift speed", &P::lift_speed_m_s, "lifting_cylinder"},
      {"shear_box_length_m", "m", "shear box length", &P::shear_box_length_m, "shear_box"},
      {"shear_box_width_m", "m", "shear box width", &P::shear_box_width_m, "shear_box"},
      {"shear_box_height_m", "m", "shear box height", &P::shear_box_height_m, "shear_box"},
      {"upper_box_length_m", "m", "draw-down upper box length", &P::upper_box_length_m, "draw_down"},
      {"upper_box_width_m", "m", "draw-down upper box width", &P::upper_box_width_m, "draw_down"},
      {"upper_box_height_m", "m", "draw-down upper box depth", &P::upper_box_height_m, "draw_down"},
      {"opening_fraction", "-", "draw-down opening / upper box length", &P::opening_fraction, "draw_down"},
      {"lower_box_length_m", "m", "draw-down lower box length", &P::lower_box_length_m, "draw_down"},
      {"lower_box_width_m", "m", "draw-down lower box width", &P::lower_box_width_m, "draw_down"},
      {"lower_box_height_m", "m", "draw-down lower box depth", &P::lower_box_height_m, "draw_down"},
      {"flap_speed_m_s", "m/s", "shear box flap lift speed", &P::flap_speed_m_s, "shear_box"},
      {"trapdoor_speed_m_s", "m/s", "draw-down trapdoor speed", &P::trapdoor_speed_m_s, "draw_down"},
      {"fill_fraction", "-", "filled fraction of the apparatus height (0 = preset)",
       &P::fill_fraction},
      {"static_speed_m_s", "m/s", "speed below which a particle counts as at rest",
       &P::static_speed_m_s},
      {"static_hold_s", "s", "how long the bed must stay static (0 = preset)", &P::static_hold_s},
      {"max_settle_s", "s", "longest settle (0 = preset)", &P::max_settle_s},
      {"finest_diameter_mm", "mm", "finer groups coarsened to this (0 = preset)",
       &P::finest_diameter_mm},
      {"simulated_width_m", "m", "boxes narrowed to this (0 = preset)", &P::simulated_width_m},
  };
  return fields;
}

// A sphere dropped on a steel plate: the shortest real DEM job (milliseconds), for
// smoke tests of the service and its throughput benchmark. Measures the rebound.
struct SphereDropParams {
  double diameter_mm = 10.0;
  double drop_height_m = 0.02;  // gap between the sphere's bottom and the plate
  double max_time_s = 1.0;
};

const std::vector<Field<SphereDropParams>>& SphereDropFields() {
  using P = SphereDropParams;
  static const std::vector<Field<P>> fields = {
      {"diameter_mm", "mm", "sphere diameter", &P::diameter_mm},
      {"drop_height_m", "m", "gap between the sphere and the plate", &P::drop_height_m},
      {"max_time_s", "s", "longest simulated time", &P::max_time_s},
  };
  return fields;
}

template <typename Params>
std::vector<ScenarioParameter> Describe(const std::vector<Field<Params>>& fields,
                                        const std::string& scenario) {
  const Params defaults;
  std::vector<ScenarioParameter> out;
  for (const Field<Params>& f : fields) {
    if (AppliesTo(f.only_for, scenario))
      out.push_back({f.name, f.unit, defaults.*(f.member), f.help});
  }
  {
    const OreModel ore;
    for (const OreField& f : OreFields()) {
      if (!AppliesTo(f.only_for, scenario)) continue;
      out.push_back({f.name, f.unit,
                     f.member ? std::optional<double>(ore.*(f.member)) : ore.*(f.shortcut),
                     f.help});
    }
  }
  return out;
}

std::vector<std::string> Names(const std::vector<ScenarioParameter>& parameters) {
  std::vector<std::string> names;
  for (const ScenarioParameter& p : parameters) names.push_back(p.name);
  return names;
}

// Sets each named parameter on `params` (and its ore); unknown names are refused.
template <typename Params>
absl::Status Apply(const ScenarioRun& run, const std::vector<Field<Params>>& fields, Params& params,
                   OreModel* ore) {
  for (const auto& [name, value] : run.parameters) {
    if (!std::isfinite(value)) {
      return absl::InvalidArgumentError(absl::StrFormat(
          "%s: parameter %s=%g must be a finite number", run.scenario, name, value));
    }
    bool found = false;
    const char* owner = nullptr;  // the scenario a field of another apparatus belongs to
    for (const Field<Params>& f : fields) {
      if (name != f.name) continue;
      if (!AppliesTo(f.only_for, run.scenario)) {
        owner = f.only_for;
        continue;
      }
      params.*(f.member) = value;
      found = true;
    }
    for (const OreField& f : OreFields()) {
      if (name != f.name) continue;
      if (!AppliesTo(f.only_for, run.scenario)) {
        owner = f.only_for;
        continue;
      }
      if (f.member) ore->*(f.member) = value;
      else ore->*(f.shortcut) = value;
      found = true;
    }
    if (!found && owner != nullptr) {
      return absl::InvalidArgumentError(absl::StrFormat(
          "%s: parameter %s belongs to %s, not to %s (it has no effect here)", run.scenario, name,
          owner, run.scenario));
    }
    if (!found) {
      const std::vector<std::string> known = Names(*ScenarioParameters(run.scenario));
      const std::string closest = ClosestName(name, known);
      return absl::InvalidArgumentError(
          absl::StrFormat("%s: unknown parameter '%s'%s (known: %s)", run.scenario, name,
                          closest.empty() ? "" : absl::StrFormat("; did you mean '%s'?", closest),
                          JoinNames(known)));
    }
  }
  return absl::OkStatus();
}

absl::Status CheckCommon(const ScenarioRun& run) {
  if (run.threads < 0 || run.threads > 1024) {
    return absl::InvalidArgumentError(
        absl::StrFormat("threads=%d must be in [0, 1024] (0 = all cores)", run.threads));
  }
  if (run.max_particles < 0) {
    return absl::InvalidArgumentError(
        absl::StrFormat("max_particles=%d must be >= 0 (0 = no cap)", run.max_particles));
  }
  return absl::OkStatus();
}

// The job's ore and model before its named parameters, which may override the density.
// An explicit model spec wins over the ore's.
void BindOre(const ScenarioRun& run, OreModel* ore) {
  if (run.ore) ApplyOre(*run.ore, ore, false);
  if (!run.model_spec.empty()) ore->model_spec = run.model_spec;
}

absl::StatusOr<CutterParams> BindCutter(const ScenarioRun& run) {
  CutterParams p;
  p.scale = run.scale;
  p.seed = run.seed;
  p.threads = run.threads;
  p.stop = run.stop;
  p.max_particles = run.max_particles;
  BindOre(run, &p.ore);
  // `cuts` is a count, the only whole-number parameter; the rest are fields.
  ScenarioRun fields_only = run;
  if (auto it = fields_only.parameters.find("cuts"); it != fields_only.parameters.end()) {
    if (!std::isfinite(it->second) || it->second != std::floor(it->second) || it->second < 1 ||
        it->second > 50) {
      return absl::InvalidArgumentError(absl::StrFormat(
          "cutter: parameter cuts=%g must be a whole number in [1, 50] (increments in the "
          "composite sample)",
          it->second));
    }
    p.cuts = static_cast<int>(it->second);
    fields_only.parameters.erase(it);
  }
  if (absl::Status s = Apply(fields_only, CutterFields(), p, &p.ore); !s.ok()) return s;
  if (absl::Status s = ValidateCutter(p); !s.ok()) return s;
  return p;
}

absl::StatusOr<LabTestParams> BindLabTest(const ScenarioRun& run) {
  absl::StatusOr<LabTest> test = ParseLabTest(run.scenario);
  if (!test.ok()) return test.status();
  LabTestParams p;
  p.test = *test;
  p.scale = run.scale;
  p.seed = run.seed;
  p.threads = run.threads;
  p.stop = run.stop;
  p.max_particles = run.max_particles;
  BindOre(run, &p.ore);
  if (absl::Status s = Apply(run, LabTestFields(), p, &p.ore); !s.ok()) return s;
  if (absl::Status s = ValidateLabTest(p); !s.ok()) return s;
  return p;
}

struct BoundSphereDrop {
  SphereDropParams drop;
  OreModel ore;
};

absl::StatusOr<BoundSphereDrop> BindSphereDrop(const ScenarioRun& run) {
  BoundSphereDrop b;
  BindOre(run, &b.ore);
  if (absl::Status s = Apply(run, SphereDropFields(), b.drop, &b.ore); !s.ok()) return s;
  if (absl::Status s = CheckRange("diameter_mm", b.drop.diameter_mm, 0.1, 1000.0, "mm"); !s.ok())
    return s;
  if (absl::Status s = CheckRange("drop_height_m", b.drop.drop_height_m, 0.0, 10.0, "m"); !s.ok())
    return s;
  if (absl::Status s = CheckRange("max_time_s", b.drop.max_time_s, 1e-3, 60.0, "s"); !s.ok())
    return s;
  absl::StatusOr<BoundModel> bound = BindOreModel(b.ore);
  if (!bound.ok()) return bound.status();
  return b;
}

// One sphere of `radius` on a steel plate of half-width `half`, its centre at `height`: the
// drop's and the roll's set-up, with the run's model, threads and cap.
absl::StatusOr<std::unique_ptr<Simulation>> SphereOnPlate(const ScenarioRun& run,
                                                          const OreModel& ore, double radius,
                                                          double half, double height) {
  absl::StatusOr<BoundModel> bound = BindOreModel(ore);
  if (!bound.ok()) return bound.status();
  SimulationConfig config;
  config.materials = bound->materials;
  config.model = bound->model;
  config.overrides = bound->overrides;
  config.threads = run.threads;
  config.max_particles = run.max_particles;
  config.walls.push_back(MakeRectangle("plate", Vec3(-half, -half, 0), Vec3(2 * half, 0, 0),
                                       Vec3(0, 2 * half, 0), kSteel));
  ParticleInit sphere;
  sphere.position = Vec3(0, 0, height);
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

absl::StatusOr<ScenarioOutcome> RunSphereDrop(const ScenarioRun& run,
                                              const std::function<void(double)>& progress) {
  absl::StatusOr<BoundSphereDrop> b = BindSphereDrop(run);
  if (!b.ok()) return b.status();
  const auto start = std::chrono::steady_clock::now();
  const double radius = 0.5e-3 * b->drop.diameter_mm;
  absl::StatusOr<std::unique_ptr<Simulation>> created =
      SphereOnPlate(run, b->ore, radius, 10 * radius, radius + b->drop.drop_height_m);
  if (!created.ok()) return created.status();
  Simulation& sim = **created;
  // Fall, touch, leave the plate, and stop at the rebound's apex (or at rest).
  const double drop_height = b->drop.drop_height_m;
  bool touched = false, left = false;
  double apex = 0.0, impact_speed = 0.0;
  // Step by step: the contact lasts only some tens of steps, and the impact speed is the
  // one just before it.
  double previous_vz = 0.0;
  while (sim.time() < b->drop.max_time_s) {
    if (absl::Status s = sim.Run(1); !s.ok()) return s;
    const double gap = sim.particles().position[0].z() - radius;
    const double vz = sim.particles().velocity[0].z();
    if (!touched && gap <= 0.0) {
      touched = true;
      impact_speed = -previous_vz;
    }
    previous_vz = vz;
    if (touched && !left && gap > 0.0 && vz > 0.0) left = true;
    if (left) {
      apex = std::max(apex, gap);
      if (vz <= 0.0) break;
    }
    if (sim.step_count() % 256 == 0) {
      if (progress) progress(std::min(0.99, sim.time() / b->drop.max_time_s));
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
  OneSphereOutcome(sim, start, left, &out);
  if (progress) progress(1.0);
  return out;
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

const std::vector<Field<SphereRollParams>>& SphereRollFields() {
  using P = SphereRollParams;
  static const std::vector<Field<P>> fields = {
      {"diameter_mm", "mm", "sphere diameter", &P::diameter_mm},
      {"launch_speed_m_s", "m/s", "speed given along the plate, no spin", &P::launch_speed_m_s},
      {"max_time_s", "s", "longest simulated time after the launch", &P::max_time_s},
  };
  return fields;
}

struct BoundSphereRoll {
  SphereRollParams roll;
  OreModel ore;
};

absl::StatusOr<BoundSphereRoll> BindSphereRoll(const ScenarioRun& run) {
  BoundSphereRoll b;
  BindOre(run, &b.ore);
  if (absl::Status s = Apply(run, SphereRollFields(), b.roll, &b.ore); !s.ok()) return s;
  if (absl::Status s = CheckRange("diameter_mm", b.roll.diameter_mm, 0.1, 1000.0, "mm"); !s.ok())
    return s;
  if (absl::Status s = CheckRange("launch_speed_m_s", b.roll.launch_speed_m_s, 1e-3, 10.0, "m/s");
      !s.ok())
    return s;
  if (absl::Status s = CheckRange("max_time_s", b.roll.max_time_s, 1e-3, 60.0, "s"); !s.ok())
    return s;
  absl::StatusOr<BoundModel> bound = BindOreModel(b.ore);
  if (!bound.ok()) return bound.status();
  return b;
}

// The sphere settles on the plate (0.05 s), is launched along x and runs until it is at
// rest or max_time_s has passed.
absl::StatusOr<ScenarioOutcome> RunSphereRoll(const ScenarioRun& run,
                                              const std::function<void(double)>& progress) {
  absl::StatusOr<BoundSphereRoll> b = BindSphereRoll(run);
  if (!b.ok()) return b.status();
  const auto start = std::chrono::steady_clock::now();
  const double radius = 0.5e-3 * b->roll.diameter_mm, v0 = b->roll.launch_speed_m_s;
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
  while (sim.time() - launched_at < b->roll.max_time_s) {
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
      if (progress) progress(std::min(0.99, (sim.time() - launched_at) / b->roll.max_time_s));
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

// ---- the scenarios, one row each ---------------------------------------------------------

std::vector<ScenarioParameter> CutterParameters(const std::string& scenario) {
  std::vector<ScenarioParameter> parameters = Describe(CutterFields(), scenario);
  parameters.push_back({"cuts", "-", 1.0,
                        "strokes across the stream, one increment each, into one composite "
                        "sample (whole number, 1 to 50)"});
  return parameters;
}

// The cutter's tallies as a scenario outcome: a group absent from the lot has no ideal
// increment, so no delimitation.
ScenarioOutcome CutterOutcome(const CutterResult& r) {
  ScenarioOutcome out;
  for (const GroupTally& g : r.groups) {
    out.groups.push_back({g.ore_diameter_mm, g.simulated_diameter_mm, g.grade_g_t, g.lot_mass_kg,
                          g.sample_mass_kg, g.lot_count, g.sample_count, std::nullopt});
    if (g.ideal_mass_kg > 0) {
      out.groups.back().delimitation = DelimitationOutcome{
          g.ideal_mass_kg,   g.delimited_count * g.particle_mass_kg, g.delimited_count,
          g.ballistic_count, g.turned_away_at_edges_count, g.turned_away_in_clear_count,
          g.gained_count};
    }
  }
  out.particles = r.particles_inserted;
  out.steps = r.steps;
  out.time_step_s = r.time_step_s;
  out.simulated_time_s = r.simulated_time_s;
  out.wall_seconds = r.wall_seconds;
  out.obstructed = r.obstructed;
  out.overflowed = r.overflowed;
  out.held_mass_kg = r.held_mass_kg;
  out.mass_balance_ok = r.mass_balance_ok;
  return out;
}

absl::StatusOr<ScenarioOutcome> RunCutterScenario(const ScenarioRun& run,
                                                  const std::function<void(double)>& progress) {
  absl::StatusOr<CutterParams> params = BindCutter(run);
  if (!params.ok()) return params.status();
  absl::StatusOr<CutterResult> r = RunCutter(*params, progress);
  if (!r.ok()) return r.status();
  if (!r->mass_balance_ok) {
    return absl::InternalError("cutter: mass balance did not close: " + r->mass_balance_note);
  }
  return CutterOutcome(*r);
}

std::vector<std::string> NoObservables(const std::string&) { return {}; }

std::vector<std::string> SphereDropObservables(const std::string&) {
  return {"impact_speed_m_s", "rebound_height_m", "rebound_ratio", "restitution"};
}

std::vector<ScenarioParameter> SphereDropParameters(const std::string& scenario) {
  return Describe(SphereDropFields(), scenario);
}

std::vector<std::string> SphereRollObservables(const std::string&) {
  return {"roll_distance_m", "roll_time_s", "rolling_speed_m_s"};
}

std::vector<ScenarioParameter> SphereRollParameters(const std::string& scenario) {
  return Describe(SphereRollFields(), scenario);
}

std::vector<ScenarioParameter> LabTestParameters(const std::string& scenario) {
  return Describe(LabTestFields(), scenario);
}

std::vector<std::string> LabTestObservables(const std::string& scenario) {
  std::vector<std::string> names;
  for (const std::string& angle : LabTestAngleNames(*ParseLabTest(scenario))) {
    names.push_back(angle + "_deg");
    names.push_back(angle + "_spread_deg");
  }
  names.push_back("bulk_density_kg_m3");
  names.push_back("fill_mass_kg");
  return names;
}

absl::StatusOr<ScenarioOutcome> RunLabTestScenario(const ScenarioRun& run,
                                                   const std::function<void(double)>& progress) {
  absl::StatusOr<LabTestParams> params = BindLabTest(run);
  if (!params.ok()) return params.status();
  absl::StatusOr<LabTestResult> r = RunLabTest(*params, progress);
  if (!r.ok()) return r.status();
  ScenarioOutcome out;
  for (const AngleReport& a : r->angles) {
    // The draw-down reports both of its angles; each name is unique per test.
    out.observables[a.name + "_deg"] = a.result.angle_deg;
    out.observables[a.name + "_spread_deg"] = a.result.spread_deg;
  }
  out.observables["bulk_density_kg_m3"] = r->bulk_density_kg_m3;
  out.observables["fill_mass_kg"] = r->fill_mass_kg;
  out.particles = r->particles;
  out.steps = r->steps;
  out.time_step_s = r->time_step_s;
  out.simulated_time_s = r->simulated_time_s;
  out.wall_seconds = r->wall_seconds;
  out.flowed = r->flowed;
  out.static_reached = r->static_reached;
  return out;
}

absl::Status CheckCutter(const ScenarioRun& run) { return BindCutter(run).status(); }
absl::Status CheckSphereDrop(const ScenarioRun& run) { return BindSphereDrop(run).status(); }
absl::Status CheckSphereRoll(const ScenarioRun& run) { return BindSphereRoll(run).status(); }
absl::Status CheckLabTest(const ScenarioRun& run) { return BindLabTest(run).status(); }

}  // namespace

const std::vector<ScenarioKind>& Scenarios() {
  static const std::vector<ScenarioKind> scenarios = {
      {.name = "cutter", .lab_test = false, .parameters = CutterParameters,
       .observables = NoObservables, .check = CheckCutter, .run = RunCutterScenario},
      {.name = "lifting_cylinder", .lab_test = true, .parameters = LabTestParameters,
       .observables = LabTestObservables, .check = CheckLabTest, .run = RunLabTestScenario},
      {.name = "shear_box", .lab_test = true, .parameters = LabTestParameters,
       .observables = LabTestObservables, .check = CheckLabTest, .run = RunLabTestScenario},
      {.name = "draw_down", .lab_test = true, .parameters = LabTestParameters,
       .observables = LabTestObservables, .check = CheckLabTest, .run = RunLabTestScenario},
      {.name = "sphere_drop", .lab_test = false, .parameters = SphereDropParameters,
       .observables = SphereDropObservables, .check = CheckSphereDrop, .run = RunSphereDrop},
      {.name = "sphere_roll", .lab_test = false, .parameters = SphereRollParameters,
       .observables = SphereRollObservables, .check = CheckSphereRoll, .run = RunSphereRoll},
  };
  return scenarios;
}

absl::StatusOr<const ScenarioKind*> FindScenario(const std::string& name) {
  for (const ScenarioKind& kind : Scenarios()) {
    if (kind.name == name) return &kind;
  }
  const std::string closest = ClosestName(name, ScenarioNames());
  return absl::NotFoundError(
      absl::StrFormat("scenario: unknown scenario '%s'%s (known: %s)", name,
                      closest.empty() ? "" : absl::StrFormat("; did you mean '%s'?", closest),
                      JoinNames(ScenarioNames())));
}

const std::vector<std::string>& ScenarioNames() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> out;
    for (const ScenarioKind& kind : Scenarios()) out.push_back(kind.name);
    return out;
  }();
  return names;
}

std::vector<std::string> LabTestNames() {
  std::vector<std::string> out;
  for (const ScenarioKind& kind : Scenarios()) {
    if (kind.lab_test) out.push_back(kind.name);
  }
  return out;
}

absl::StatusOr<std::vector<ScenarioParameter>> ScenarioParameters(const std::string& scenario) {
  absl::StatusOr<const ScenarioKind*> kind = FindScenario(scenario);
  if (!kind.ok()) return kind.status();
  return (*kind)->parameters(scenario);
}

absl::StatusOr<std::vector<std::string>> ScenarioObservables(const std::string& scenario) {
  absl::StatusOr<const ScenarioKind*> kind = FindScenario(scenario);
  if (!kind.ok()) return kind.status();
  return (*kind)->observables(scenario);
}

absl::Status ValidateScenarioRun(const ScenarioRun& run) {
  absl::StatusOr<const ScenarioKind*> kind = FindScenario(run.scenario);
  if (!kind.ok()) return absl::InvalidArgumentError(kind.status().message());
  if (absl::Status s = CheckCommon(run); !s.ok()) return s;
  return (*kind)->check(run);
}

absl::StatusOr<ScenarioOutcome> RunScenario(const ScenarioRun& run,
                                            const std::function<void(double)>& progress) {
  if (absl::Status s = ValidateScenarioRun(run); !s.ok()) return s;
  return (*FindScenario(run.scenario))->run(run, progress);
}

const char* KernelVersion() { return CROSSCUT_KERNEL_VERSION; }

}  // namespace dem::scenario
