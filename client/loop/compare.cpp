#include "client/loop/compare.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <regex>
#include <set>

#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "client/summary_stats.h"
#include "server/convert.h"

namespace crosscut {
namespace {

using dem::scenario::ConditionText;
using dem::scenario::Measurement;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::string Key(const std::string& scenario, const dem::scenario::Condition& condition) {
  return scenario + "|" + ConditionText(condition);
}

// The values each (scenario, condition) gave for each observable, over the replicates.
struct Runs {
  int64_t count = 0;
  std::map<std::string, std::vector<double>> values;
};

std::map<std::string, Runs> CollectRuns(const std::vector<Measurement>& rows,
                                        const v1::JobList& jobs, std::string* kernel) {
  std::map<std::string, std::set<std::string>> wanted;
  for (const Measurement& m : rows) wanted[Key(m.scenario, m.condition)].insert(m.observable);
  std::map<std::string, Runs> runs;
  for (const v1::JobRecord& j : jobs.jobs()) {
    if (j.state() != v1::DONE) continue;
    dem::scenario::Condition condition(j.spec().parameters().begin(), j.spec().parameters().end());
    const std::string key = Key(j.spec().scenario(), condition);
    const auto it = wanted.find(key);
    if (it == wanted.end()) continue;
    if (kernel->empty()) *kernel = j.result().kernel_version();
    const dem::scenario::ScenarioOutcome outcome = ToScenarioOutcome(j.result());
    Runs& r = runs[key];
    ++r.count;
    for (const std::string& observable : it->second) {
      if (std::optional<double> v = dem::scenario::ObservableValue(outcome, observable))
        r.values[observable].push_back(*v);
    }
  }
  return runs;
}

std::string Num(double v) { return FormatFigure(v); }
std::string Unit(const std::string& unit) { return UnitSuffix(unit); }

// "the 15 mm group's extraction (cutter.extraction_15mm_pct)", or the plain name.
std::string Named(const std::string& scenario, const std::string& observable) {
  const std::string words = DescribeObservable(observable);
  const std::string name = scenario + "." + observable;
  return words.empty() ? name : words + " (" + name + ")";
}

}  // namespace

std::string PredictionSpecYaml(const std::vector<Measurement>& rows, const std::string& name,
                               const std::string& model_spec, const std::string& scale,
                               int replicates, int64_t first_seed) {
  std::vector<std::string> scenarios;
  std::vector<std::pair<std::string, dem::scenario::Condition>> points;
  std::set<std::string> seen;
  for (const Measurement& m : rows) {
    if (std::find(scenarios.begin(), scenarios.end(), m.scenario) == scenarios.end())
      scenarios.push_back(m.scenario);
    if (seen.insert(Key(m.scenario, m.condition)).second) points.emplace_back(m.scenario, m.condition);
  }
  std::string yaml = absl::StrFormat(
      "name: \"%s\"\nscenario: [%s]\nscale: %s\nmodel: \"%s\"\nreplicates: %d\n"
      "seeds: {policy: paired, first: %d}\ndesign:\n  kind: list\n  points:\n",
      name, absl::StrJoin(scenarios, ", "), scale, model_spec, replicates, first_seed);
  for (const auto& [scenario, condition] : points) {
    std::string values = "scenario: " + scenario;
    for (const auto& [parameter, v] : condition) values += absl::StrFormat(", %s: %.17g", parameter, v);
    yaml += "    - {" + values + "}\n";
  }
  return yaml;
}

double ComparisonReport::chi2_per_dof() const { return dof > 0 ? chi2 / dof : kNaN; }

ComparisonReport Compare(const std::vector<Measurement>& rows, const v1::JobList& jobs) {
  ComparisonReport report;
  const std::map<std::string, Runs> runs = CollectRuns(rows, jobs, &report.kernel_version);
  std::map<std::pair<std::string, std::string>, std::vector<const RowComparison*>> by_observable;
  for (const Measurement& m : rows) {
    RowComparison r;
    r.measured = m;
    r.u = m.uncertainty();
    const auto it = runs.find(Key(m.scenario, m.condition));
    std::vector<double> values;
    if (it != runs.end()) {
      r.runs = it->second.count;
      const auto v = it->second.values.find(m.observable);
      if (v != it->second.values.end()) values = v->second;
    }
    r.n = static_cast<int64_t>(values.size());
    const MeanSd stats = Summarise(values);
    r.predicted = r.n > 0 ? stats.mean : kNaN;
    r.sd = r.n > 1 ? stats.sd : kNaN;
    r.se = r.n >= kMinReplicatesForSe ? stats.sd / std::sqrt(static_cast<double>(r.n)) : kNaN;
    if (r.n > 0 && r.n < kMinReplicatesForSe) report.se_estimated = false;
    const double se = std::isfinite(r.se) ? r.se : 0.0;
    r.z = r.n > 0 ? (r.predicted - m.value) / std::sqrt(r.u * r.u + se * se) : kNaN;
    r.flag = std::isfinite(r.z) && std::abs(r.z) > 2.0;
    if (std::isfinite(r.z)) {
      report.chi2 += r.z * r.z;
      ++report.dof;
    }
    report.rows.push_back(r);
  }
  for (const RowComparison& r : report.rows) {
    by_observable[{r.measured.scenario, r.measured.observable}].push_back(&r);
  }
  for (const auto& [key, members] : by_observable) {
    ObservableSummary s{key.first, key.second, members.front()->measured.unit, 0, 0.0, 0.0};
    double squares = 0.0, zs = 0.0;
    for (const RowComparison* r : members) {
      if (!std::isfinite(r->z)) continue;
      ++s.rows;
      squares += (r->predicted - r->measured.value) * (r->predicted - r->measured.value);
      zs += r->z;
    }
    s.rmse = s.rows > 0 ? std::sqrt(squares / s.rows) : kNaN;
    s.mean_z = s.rows > 0 ? zs / s.rows : kNaN;
    report.observables.push_back(s);
  }
  return report;
}

std::string FormatFigure(double v) {
  return std::isfinite(v) ? absl::StrFormat("%.4g", v) : "-";
}

std::string UnitSuffix(const std::string& unit) {
  return unit == "1" || unit == "-" ? "" : " " + unit;
}

std::string DescribeObservable(const std::string& observable) {
  static const std::regex group(R"((extraction|sample_share)_([0-9.]+)mm_pct)");
  std::smatch m;
  if (std::regex_match(observable, m, group)) {
    return absl::StrFormat("the %s mm group's %s", m[2].str(),
                           m[1].str() == "extraction" ? "extraction" : "share of the sample");
  }
  return "";
}

std::vector<std::string> WhereItFails(const ComparisonReport& report, size_t max_rows) {
  std::vector<std::string> out;
  std::vector<const RowComparison*> flagged;
  for (const RowComparison& r : report.rows)
    if (r.flag) flagged.push_back(&r);
  std::sort(flagged.begin(), flagged.end(), [](const RowComparison* a, const RowComparison* b) {
    return std::abs(a->z) > std::abs(b->z);
  });
  for (size_t k = 0; k < flagged.size() && k < max_rows; ++k) {
    const RowComparison& r = *flagged[k];
    const std::string condition = ConditionText(r.measured.condition);
    out.push_back(absl::StrFormat(
        "%s at %s: measured %s +/- %s%s, predicted %s%s%s (z = %+.1f): the model is %s",
        Named(r.measured.scenario, r.measured.observable),
        condition.empty() ? "the defaults" : condition, Num(r.measured.value), Num(r.u),
        Unit(r.measured.unit), Num(r.predicted),
        std::isfinite(r.se) ? " +/- " + Num(r.se) : " (SE not estimated)", Unit(r.measured.unit),
        r.z, r.z > 0 ? "too high" : "too low"));
  }
  if (flagged.size() > max_rows) {
    out.push_back(absl::StrFormat("and %d more rows beyond 2 sigma", flagged.size() - max_rows));
  }
  // Trends: rows of one observable whose conditions differ in one parameter only, a
  // parameter a row leaves unset counting at the scenario's default (so the defaults'
  // row joins the line of a row that changes one thing).
  std::map<std::string, std::set<std::string>> named;  // scenario|observable -> parameters
  for (const RowComparison& r : report.rows)
    for (const auto& [parameter, value] : r.measured.condition)
      named[r.measured.scenario + "|" + r.measured.observable].insert(parameter);
  auto effective = [&](const RowComparison& r) {
    dem::scenario::Condition c = r.measured.condition;
    absl::StatusOr<std::vector<dem::scenario::ScenarioParameter>> parameters =
        dem::scenario::ScenarioParameters(r.measured.scenario);
    if (!parameters.ok()) return c;
    for (const std::string& name : named[r.measured.scenario + "|" + r.measured.observable]) {
      for (const auto& p : *parameters)
        if (p.name == name && p.default_value && !c.count(name)) c[name] = *p.default_value;
    }
    return c;
  };
  struct Line {
    std::string parameter;
    std::vector<const RowComparison*> members;
  };
  std::map<std::string, Line> lines;
  std::map<const RowComparison*, dem::scenario::Condition> at;
  for (const RowComparison& r : report.rows) {
    if (!std::isfinite(r.z)) continue;
    at[&r] = effective(r);
    for (const auto& [parameter, value] : at[&r]) {
      dem::scenario::Condition rest = at[&r];
      rest.erase(parameter);
      Line& line = lines[r.measured.scenario + "|" + r.measured.observable + "|" + parameter +
                         "|" + ConditionText(rest)];
      line.parameter = parameter;
      line.members.push_back(&r);
    }
  }
  for (auto& [key, line] : lines) {
    std::vector<const RowComparison*>& members = line.members;
    const std::string& parameter = line.parameter;
    if (members.size() < 2) continue;
    std::sort(members.begin(), members.end(), [&](const RowComparison* a, const RowComparison* b) {
      return at[a].at(parameter) < at[b].at(parameter);
    });
    const RowComparison& lo = *members.front();
    const RowComparison& hi = *members.back();
    const double measured = hi.measured.value - lo.measured.value;
    const double predicted = hi.predicted - lo.predicted;
    auto var = [](const RowComparison& r) {
      return r.u * r.u + (std::isfinite(r.se) ? r.se * r.se : 0.0);
    };
    const double noise = std::sqrt(var(lo) + var(hi));
    if (measured * predicted < 0 && std::abs(predicted - measured) > 2.0 * noise) {
      out.push_back(absl::StrFormat(
          "the trend along %s is the wrong way round: from %s=%g to %g, %s measured %s by %s%s, "
          "predicted %s by %s",
          parameter, parameter, at[&lo].at(parameter), at[&hi].at(parameter),
          Named(lo.measured.scenario, lo.measured.observable), measured > 0 ? "rises" : "falls",
          Num(std::abs(measured)), Unit(lo.measured.unit), predicted > 0 ? "rises" : "falls",
          Num(std::abs(predicted))));
    }
  }
  return out;
}

}  // namespace crosscut
