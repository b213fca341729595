#include "client/report/labels.h"

#include <vector>

#include "dem/scenarios/measurable.h"
#include "dem/scenarios/ore.h"

namespace crosscut::report {

std::string UnitOf(const std::string& scenario, const std::string& observable) {
  absl::StatusOr<std::vector<dem::scenario::ObservableSpec>> known =
      dem::scenario::MeasurableObservables(scenario, dem::scenario::PaperOre());
  if (!known.ok()) return "";
  for (const dem::scenario::ObservableSpec& o : *known) {
    if (o.name == observable) return o.unit == "1" || o.unit == "-" ? "" : o.unit;
  }
  return "";
}

std::string WithUnit(const std::string& name, const std::string& unit) {
  return unit.empty() || unit == "-" || unit == "1" ? name : name + " (" + unit + ")";
}

}  // namespace crosscut::report
