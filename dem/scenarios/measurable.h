#pragma once
// What a measurement can name: each scenario's observables with their units (a cutter's
// per size group of its ore), the value a run gives for one, and the conditions of a
// measurement (the scenario's parameters that differ from the defaults). The one place a
// measured row is checked, by the client that reads a file and by the server that stores
// it. Knows nothing of files, RPC or SQL.
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "dem/scenarios/catalog.h"
#include "dem/scenarios/ore.h"

namespace dem::scenario {

struct ObservableSpec {
  std::string name;  // as a measurement names it, e.g. repose_angle_deg, extraction_15mm_pct
  std::string unit;  // deg, kg/m3, %, g/t, m/s, m, 1
  std::string help;
};

// Lab tests: their angles, bulk density and fill mass (not the spreads, which are the
// measurement's own diagnostics). Sphere drop: its four. Cutter, per size group D of the
// ore: extraction_Dmm_pct (paper Eq. 1), sample_share_Dmm_pct (paper Table 8's sample
// size distribution); and sample_grade_g_t, bias_pct (Table 8).
absl::StatusOr<std::vector<ObservableSpec>> MeasurableObservables(const std::string& scenario,
                                                                  const Ore& ore);

// The value one run gives for an observable; nullopt when it gives none: an angle of a
// bed that did not flow, a cutter share of an empty sample, an unknown name.
std::optional<double> ObservableValue(const ScenarioOutcome& outcome,
                                      const std::string& observable);

// Parameter name -> value; what a measurement changed from the scenario's defaults.
using Condition = std::map<std::string, double>;
// "aperture_mm=15 velocity_cm_s=45" (spaces or semicolons between; "" = the defaults).
// Errors begin "condition=...".
absl::StatusOr<Condition> ParseCondition(const std::string& text);
// The canonical text: names in order, values as %.12g, one space between.
std::string ConditionText(const Condition& condition);

struct Measurement {
  std::string file;  // the file it came from ("" when none), named in messages with the line
  int64_t line = 0;  // in that file (0: none)
  std::string scenario;
  Condition condition;
  std::string observable;
  double value = 0.0;
  double sd = 0.0;  // the spread of the repeats (one repeat: the value's uncertainty)
  int64_t repeats = 1;
  std::string unit, source;
  // The standard uncertainty of the value: sd / sqrt(repeats).
  double uncertainty() const;
};

// Checks one measurement: the scenario, the condition's parameter names and ranges, the
// observable, the unit (the observable's, exactly), a finite value, sd > 0, repeats >= 1.
// The message is `field=value must be rule[; did you mean 'x'?]`; callers put the file
// and line (or the row) in front.
absl::Status CheckMeasurement(const Measurement& m, const Ore& ore);

}  // namespace dem::scenario
