#include "dem/scenarios/measurable.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <sstream>

#include "absl/strings/str_format.h"
#include "dem/model_spec.h"
#include "dem/scenarios/lab_tests.h"

namespace dem::scenario {
namespace {

std::string GroupName(double diameter_mm) { return absl::StrFormat("%gmm", diameter_mm); }

std::vector<ObservableSpec> CutterObservables(const Ore& ore) {
  std::vector<ObservableSpec> out;
  for (const SizeGroup& g : ore.groups) {
    out.push_back({"extraction_" + GroupName(g.diameter_mm) + "_pct", "%",
                   absl::StrFormat("paper Eq. 1 for the %g mm group: its share of the sample "
                                   "over its share of the lot",
                                   g.diameter_mm)});
  }
  for (const SizeGroup& g : ore.groups) {
    out.push_back({"sample_share_" + GroupName(g.diameter_mm) + "_pct", "%",
                   absl::StrFormat("the %g mm group's share of the sample by mass (paper "
                                   "Table 8)",
                                   g.diameter_mm)});
  }
  out.push_back({"sample_grade_g_t", ore.grade_unit, "the sample's grade (paper Table 8)"});
  out.push_back({"bias_pct", "%", "(sample grade - lot grade) / lot grade (paper Table 8)"});
  return out;
}

// Where each lab test takes its angle (docs/lab-tests.md).
std::string AngleHelp(const std::string& scenario, const std::string& angle) {
  if (scenario == "lifting_cylinder") return "the heap's repose angle, paper Table 3";
  if (scenario == "shear_box") return "the slope left when the flap opens, paper Table 3";
  return angle == "repose_angle" ? "the lower box's heap, paper Table 3"
                                 : "the upper box's two slopes, paper Table 3";
}

std::vector<ObservableSpec> LabObservables(const std::string& scenario) {
  std::vector<ObservableSpec> out;
  for (const std::string& angle : LabTestAngleNames(*ParseLabTest(scenario))) {
    out.push_back({angle + "_deg", "deg", AngleHelp(scenario, angle)});
  }
  out.push_back({"bulk_density_kg_m3", "kg/m3", "the poured fill's bulk density"});
  out.push_back({"fill_mass_kg", "kg", "the mass poured in"});
  return out;
}

std::vector<ObservableSpec> SphereDropObservableSpecs() {
  return {{"impact_speed_m_s", "m/s", "speed at first contact"},
          {"rebound_height_m", "m", "apex of the first rebound"},
          {"rebound_ratio", "1", "rebound height over drop height"},
          {"rebound_spin_rad_s", "rad/s",
           "spin about the release's axis (+y) as the sphere leaves the plate (spin_rad_s if it "
           "never touched)"},
          {"restitution", "1", "sqrt(rebound ratio)"}};
}

std::vector<ObservableSpec> SphereRollObservableSpecs() {
  return {{"roll_distance_m", "m", "distance from the launch to rest (or to max_time_s)"},
          {"roll_time_s", "s", "time from the launch to rest (or max_time_s)"},
          {"rolling_speed_m_s", "m/s", "speed when the slide has turned into rolling"}};
}

std::vector<ObservableSpec> SpherePairObservableSpecs() {
  return {{"contact_speed_m_s", "m/s", "relative speed just before the touch"},
          {"contact_time_s", "s", "how long the first contact overlaps (the spring's push, then the plastic overlap undone)"},
          {"pair_restitution", "1", "separation speed over contact speed (0: they stay together)"},
          {"separation_speed_m_s", "m/s", "relative speed when parted again (0: they stay together)"}};
}

// The cutter's per-group figures from the tallies; nullopt for an empty sample or lot.
std::optional<double> CutterValue(const ScenarioOutcome& out, const std::string& observable) {
  double lot = 0.0, sample = 0.0, lot_gold = 0.0, sample_gold = 0.0;
  for (const GroupOutcome& g : out.groups) {
    lot += g.lot_mass_kg;
    sample += g.sample_mass_kg;
    lot_gold += g.lot_mass_kg * g.grade_g_t;
    sample_gold += g.sample_mass_kg * g.grade_g_t;
  }
  if (!(lot > 0.0) || !(sample > 0.0)) return std::nullopt;
  if (observable == "sample_grade_g_t") return sample_gold / sample;
  if (observable == "bias_pct") return 100.0 * (sample_gold / sample) / (lot_gold / lot) - 100.0;
  for (const GroupOutcome& g : out.groups) {
    const std::string group = GroupName(g.diameter_mm);
    if (observable == "extraction_" + group + "_pct") {
      if (!(g.lot_mass_kg > 0.0)) return std::nullopt;
      return 100.0 * (g.sample_mass_kg / sample) / (g.lot_mass_kg / lot);
    }
    if (observable == "sample_share_" + group + "_pct") return 100.0 * g.sample_mass_kg / sample;
  }
  return std::nullopt;
}

}  // namespace

absl::StatusOr<std::vector<ObservableSpec>> MeasurableObservables(const std::string& scenario,
                                                                  const Ore& ore) {
  absl::StatusOr<const ScenarioKind*> kind = FindScenario(scenario);
  if (!kind.ok()) return kind.status();
  if (scenario == "cutter") return CutterObservables(ore);
  if ((*kind)->lab_test) return LabObservables(scenario);
  if (scenario == "sphere_drop") return SphereDropObservableSpecs();
  if (scenario == "sphere_roll") return SphereRollObservableSpecs();
  if (scenario == "sphere_pair") return SpherePairObservableSpecs();
  return std::vector<ObservableSpec>{};
}

std::optional<double> ObservableValue(const ScenarioOutcome& outcome,
                                      const std::string& observable) {
  if (!outcome.groups.empty()) return CutterValue(outcome, observable);
  const auto it = outcome.observables.find(observable);
  if (it == outcome.observables.end() || !std::isfinite(it->second)) return std::nullopt;
  // A bed that did not flow has no angle of repose (as the calibration fit counts it).
  const bool angle = observable.size() > 4 && observable.rfind("_deg") == observable.size() - 4;
  if (angle && !outcome.flowed) return std::nullopt;
  return it->second;
}

absl::StatusOr<Condition> ParseCondition(const std::string& text) {
  Condition out;
  std::string items = text;
  std::replace(items.begin(), items.end(), ';', ' ');
  std::istringstream words(items);
  std::string item;
  while (words >> item) {
    const size_t eq = item.find('=');
    if (eq == std::string::npos || eq == 0 || eq + 1 == item.size()) {
      return absl::InvalidArgumentError(absl::StrFormat(
          "condition=%s must be name=value pairs, e.g. aperture_mm=15 velocity_cm_s=45 ('%s' is "
          "not)",
          text, item));
    }
    const std::string name = item.substr(0, eq), value = item.substr(eq + 1);
    char* end = nullptr;
    errno = 0;
    const double v = std::strtod(value.c_str(), &end);
    if (end != value.c_str() + value.size() || errno == ERANGE || !std::isfinite(v)) {
      return absl::InvalidArgumentError(absl::StrFormat(
          "condition=%s must give numbers: %s=%s is not a finite number", text, name, value));
    }
    if (out.count(name)) {
      return absl::InvalidArgumentError(
          absl::StrFormat("condition=%s must name %s once", text, name));
    }
    out[name] = v;
  }
  return out;
}

std::string ConditionText(const Condition& condition) {
  std::string out;
  for (const auto& [name, v] : condition) {
    out += absl::StrFormat("%s%s=%.12g", out.empty() ? "" : " ", name, v);
  }
  return out;
}

double Measurement::uncertainty() const {
  return sd / std::sqrt(static_cast<double>(std::max<int64_t>(1, repeats)));
}

absl::Status CheckMeasurement(const Measurement& m, const Ore& ore) {
  const std::vector<std::string>& scenarios = ScenarioNames();
  if (std::find(scenarios.begin(), scenarios.end(), m.scenario) == scenarios.end()) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "scenario=%s must be one of %s%s", m.scenario, JoinNames(scenarios),
        ClosestName(m.scenario, scenarios).empty()
            ? ""
            : absl::StrFormat("; did you mean '%s'?", ClosestName(m.scenario, scenarios))));
  }
  ScenarioRun run;
  run.scenario = m.scenario;
  run.parameters = m.condition;
  run.ore = ore;
  if (absl::Status s = ValidateScenarioRun(run); !s.ok()) {
    return absl::InvalidArgumentError(
        absl::StrFormat("condition=%s: %s", ConditionText(m.condition), s.message()));
  }
  absl::StatusOr<std::vector<ObservableSpec>> observables = MeasurableObservables(m.scenario, ore);
  if (!observables.ok()) return observables.status();
  std::vector<std::string> names;
  const ObservableSpec* found = nullptr;
  for (const ObservableSpec& o : *observables) {
    names.push_back(o.name);
    if (o.name == m.observable) found = &o;
  }
  if (found == nullptr) {
    const std::string closest = ClosestName(m.observable, names);
    return absl::InvalidArgumentError(absl::StrFormat(
        "observable=%s must be one of %s's: %s%s", m.observable, m.scenario, JoinNames(names),
        closest.empty() ? "" : absl::StrFormat("; did you mean '%s'?", closest)));
  }
  if (m.unit != found->unit) {
    return absl::InvalidArgumentError(
        absl::StrFormat("unit=%s must be %s, the unit of %s.%s", m.unit, found->unit, m.scenario,
                        m.observable));
  }
  if (!std::isfinite(m.value)) {
    return absl::InvalidArgumentError(absl::StrFormat("value=%g must be finite", m.value));
  }
  if (!(m.sd > 0.0) || !std::isfinite(m.sd)) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "sd=%g must be a number > 0 (a measurement without its uncertainty cannot be weighed)",
        m.sd));
  }
  if (m.repeats < 1) {
    return absl::InvalidArgumentError(absl::StrFormat("repeats=%d must be >= 1", m.repeats));
  }
  return absl::OkStatus();
}

}  // namespace dem::scenario
