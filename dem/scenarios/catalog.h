#pragma once
// Every scenario behind one data interface, for the sweep service: a job names its
// scenario and sets parameters by name (the names `crosscut scenarios` lists), and
// gets back per-group tallies, named observables and diagnostics. Knows nothing of RPC
// or SQL; the worker turns protos into a ScenarioRun and the outcome back.
#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <stop_token>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "dem/scenarios/common.h"
#include "dem/scenarios/delimitation.h"
#include "dem/scenarios/ore.h"

namespace dem::scenario {

struct ScenarioParameter {
  std::string name;  // as a sweep spec writes it, e.g. aperture_mm
  std::string unit;
  std::optional<double> default_value;  // unset: taken from the model spec
  std::string help;
};

struct ScenarioRun {
  std::string scenario;                      // one of ScenarioNames()
  std::map<std::string, double> parameters;  // unset ones keep their defaults
  Scale scale = Scale::kSmoke;
  std::string model_spec;  // a spec or a named model; empty = the ore's, else the paper's
  std::optional<Ore> ore;  // unset = the paper's ore
  uint64_t seed = 1;
  int threads = 1;
  int64_t max_particles = 0;  // 0 = no cap
  // Asked to stop (the worker lost the lease or is shutting down): the run ends at its
  // next progress report with a CancelledError. Not physics: results do not depend on it.
  std::stop_token stop;
};

struct GroupOutcome {
  // The ore's size group (as the user gave it), and the diameter the preset simulated
  // for it (smoke: 4 times larger).
  double diameter_mm = 0.0, simulated_diameter_mm = 0.0, grade_g_t = 0.0;
  double lot_mass_kg = 0.0, sample_mass_kg = 0.0;
  int64_t lot_count = 0, sample_count = 0;
  std::optional<DelimitationOutcome> delimitation;  // cutter runs only
};

struct ScenarioOutcome {
  std::vector<GroupOutcome> groups;           // cutter
  std::map<std::string, double> observables;  // lab tests, sphere drop
  int64_t particles = 0, steps = 0;
  double time_step_s = 0.0, simulated_time_s = 0.0, wall_seconds = 0.0;
  bool obstructed = false, overflowed = false, mass_balance_ok = true;
  double held_mass_kg = 0.0;
  bool flowed = true, static_reached = true;
};

// One scenario: what it takes, what it reports, how a run is checked and run. The one
// table of them (catalog.cpp) is what every name lookup goes through.
struct ScenarioKind {
  std::string name;
  bool lab_test = false;  // a calibration lab test (lifting_cylinder, shear_box, draw_down)
  std::vector<ScenarioParameter> (*parameters)(const std::string& scenario) = nullptr;
  std::vector<std::string> (*observables)(const std::string& scenario) = nullptr;
  absl::Status (*check)(const ScenarioRun& run) = nullptr;
  absl::StatusOr<ScenarioOutcome> (*run)(const ScenarioRun& run,
                                         const std::function<void(double)>& progress) = nullptr;
};
const std::vector<ScenarioKind>& Scenarios();
// NotFound with did-you-mean and the known names for an unknown one.
absl::StatusOr<const ScenarioKind*> FindScenario(const std::string& name);

// cutter, lifting_cylinder, shear_box, draw_down, sphere_drop, sphere_roll, sphere_pair.
const std::vector<std::string>& ScenarioNames();
// The scenarios that are calibration lab tests.
std::vector<std::string> LabTestNames();
// The parameters a scenario takes by name, with units and defaults; NotFound with the
// known names for an unknown scenario.
absl::StatusOr<std::vector<ScenarioParameter>> ScenarioParameters(const std::string& scenario);
// The named observables a scenario reports (the cutter reports tallies instead: none).
absl::StatusOr<std::vector<std::string>> ScenarioObservables(const std::string& scenario);
// Checks the scenario, every parameter name ("did you mean") and value range, the model
// spec and the caps, without running anything.
absl::Status ValidateScenarioRun(const ScenarioRun& run);
// Runs it; `progress` (may be empty) receives the completed fraction.
absl::StatusOr<ScenarioOutcome> RunScenario(const ScenarioRun& run,
                                            const std::function<void(double)>& progress);

// "<project version>+<commit>" of the kernel that ran a job, stored with every result.
const char* KernelVersion();

}  // namespace dem::scenario
