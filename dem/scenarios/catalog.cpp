#include "dem/scenarios/catalog.h"

#include <algorithm>
#include <cmath>

#include "absl/strings/str_format.h"
#include "crosscut/kernel_version.h"  // generated at build time (scripts/kernel_version.cmake)
#include "dem/model_spec.h"
#include "dem/scenarios/cutter.h"
#include "dem/scenarios/cutter_tally.h"
#include "dem/scenarios/lab_tests.h"
#include "dem/scenarios/parameter_fields.h"
#include "dem/scenarios/sphere_tests.h"
#include "dem/simulation.h"

namespace dem::scenario {
namespace {

using fields::Apply;
using fields::BindOre;
using fields::Describe;
using fields::Field;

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
      {"until_fse_free_se_pct", "%",
       "strike until every group's Eq. 1 without the FSE has an SE at most this (0 = off)",
       &P::until_fse_free_se_pct},
      {"until_eq1_se_pct", "%",
       "strike until every group's Eq. 1 has a stroke-jackknife SE at most this (0 = off)",
       &P::until_eq1_se_pct},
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

absl::StatusOr<CutterParams> BindCutter(const ScenarioRun& run) {
  CutterParams p;
  p.scale = run.scale;
  p.seed = run.seed;
  p.threads = run.threads;
  p.stop = run.stop;
  p.max_particles = run.max_particles;
  BindOre(run, &p.ore);
  // `cuts` and `max_cuts` are counts, the only whole-number parameters; the rest are fields.
  ScenarioRun fields_only = run;
  for (auto [name, count] : {std::pair{"cuts", &p.cuts}, std::pair{"max_cuts", &p.max_cuts}}) {
    auto it = fields_only.parameters.find(name);
    if (it == fields_only.parameters.end()) continue;
    if (!std::isfinite(it->second) || it->second != std::floor(it->second) || it->second < 1 ||
        it->second > 50) {
      return absl::InvalidArgumentError(absl::StrFormat(
          "cutter: parameter %s=%g must be a whole number in [1, 50] (strokes in the "
          "composite sample)",
          name, it->second));
    }
    *count = static_cast<int>(it->second);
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

// ---- the scenarios, one row each ---------------------------------------------------------

std::vector<ScenarioParameter> CutterParameters(const std::string& scenario) {
  std::vector<ScenarioParameter> parameters =
      Describe(CutterFields(), scenario, CutterParams{}.ore);
  parameters.push_back({"cuts", "-", 1.0,
                        "strokes across the stream, one increment each, into one composite "
                        "sample (whole number, 1 to 50; with a stopping rule, the fewest)"});
  parameters.push_back({"max_cuts", "-", static_cast<double>(CutterParams{}.max_cuts),
                        "most strokes a stopping rule (until_*_se_pct) may take (whole "
                        "number, 3 to 50)"});
  return parameters;
}

// The cutter's tallies as a scenario outcome: a group absent from the lot has no ideal
// increment, so no delimitation.
ScenarioOutcome CutterOutcome(const CutterResult& r) {
  ScenarioOutcome out;
  for (const GroupTally& g : r.groups) {
    out.groups.push_back({g.ore_diameter_mm, g.simulated_diameter_mm, g.grade_g_t, g.lot_mass_kg,
                          g.sample_mass_kg, g.lot_count, g.sample_count, std::nullopt});
    if (g.ideal_mass_kg > 0) out.groups.back().delimitation = DelimitationOf(g);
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

std::vector<ScenarioParameter> LabTestParameters(const std::string& scenario) {
  return Describe(LabTestFields(), scenario, LabTestParams{}.ore);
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
      {.name = "sphere_pair", .lab_test = false, .parameters = SpherePairParameters,
       .observables = SpherePairObservables, .check = CheckSpherePair, .run = RunSpherePair},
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
