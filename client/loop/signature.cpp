#include "client/loop/signature.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>

#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "client/summary_stats.h"
#include "server/convert.h"

namespace crosscut {
namespace {

using dem::scenario::Condition;
using dem::scenario::ConditionText;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::string RunKey(const std::string& model, const std::string& scenario,
                   const Condition& condition) {
  return model + "|" + scenario + "|" + ConditionText(condition);
}

std::string Quoted(const std::string& text) {
  std::string out = "\"";
  for (char ch : text) {
    if (ch == '"' || ch == '\\') out += '\\';
    out += ch;
  }
  return out + "\"";
}

}  // namespace

std::string SignatureRow::Label() const {
  const std::string where = ConditionText(condition);
  return scenario + "." + observable + " at " + (where.empty() ? "defaults" : where);
}

absl::StatusOr<std::vector<SignatureRow>> SignatureRows(
    const std::vector<dem::scenario::Measurement>& rows, const dem::scenario::Ore& ore) {
  std::vector<SignatureRow> out;
  std::vector<std::pair<std::string, Condition>> conditions;
  std::set<std::string> measured;
  for (size_t i = 0; i < rows.size(); ++i) {
    const dem::scenario::Measurement& m = rows[i];
    out.push_back({m.scenario, m.condition, m.observable, m.unit, static_cast<int>(i)});
    measured.insert(RunKey("", m.scenario, m.condition) + "|" + m.observable);
    if (std::find(conditions.begin(), conditions.end(), std::pair{m.scenario, m.condition}) ==
        conditions.end()) {
      conditions.emplace_back(m.scenario, m.condition);
    }
  }
  for (const auto& [scenario, condition] : conditions) {
    absl::StatusOr<std::vector<dem::scenario::ObservableSpec>> observables =
        dem::scenario::MeasurableObservables(scenario, ore);
    if (!observables.ok()) return observables.status();
    for (const dem::scenario::ObservableSpec& o : *observables) {
      if (measured.count(RunKey("", scenario, condition) + "|" + o.name)) continue;
      out.push_back({scenario, condition, o.name, o.unit, -1});
    }
  }
  return out;
}

absl::StatusOr<std::vector<std::vector<std::string>>> DesignModels(
    const dem::ModelSpec& model, const std::string& model_as_stored,
    const std::vector<Candidate>& candidates, const std::vector<RetuneKnob>& knobs) {
  std::vector<std::vector<std::string>> out;
  for (const Candidate& c : candidates) {
    std::vector<std::string> specs;
    for (const SignaturePoint& p : SignatureDesign(c, knobs)) {
      bool at_values = true;
      for (size_t j = 0; j < knobs.size(); ++j) at_values = at_values && p.retune[j] == knobs[j].value;
      // The model as it is runs under its stored text: compare's jobs, reused.
      if (!p.strength && at_values) {
        specs.push_back(model_as_stored);
        continue;
      }
      absl::StatusOr<std::string> spec =
          ModelAtPoint(model, p.strength ? &c : nullptr, p.strength.value_or(0.0), knobs, p.retune);
      if (!spec.ok()) {
        return absl::InvalidArgumentError(
            absl::StrFormat("candidate %s: %s", c.name, spec.status().message()));
      }
      specs.push_back(*spec);
    }
    out.push_back(std::move(specs));
  }
  return out;
}

std::string ModelsAtRowsYaml(const std::vector<SignatureRow>& rows,
                             const std::vector<std::string>& models, const std::string& name,
                             const std::string& scale, int replicates) {
  std::vector<std::string> scenarios;
  std::vector<std::pair<std::string, Condition>> conditions;
  for (const SignatureRow& r : rows) {
    if (std::find(scenarios.begin(), scenarios.end(), r.scenario) == scenarios.end())
      scenarios.push_back(r.scenario);
    if (std::find(conditions.begin(), conditions.end(), std::pair{r.scenario, r.condition}) ==
        conditions.end()) {
      conditions.emplace_back(r.scenario, r.condition);
    }
  }
  std::vector<std::string> distinct;
  for (const std::string& spec : models)
    if (std::find(distinct.begin(), distinct.end(), spec) == distinct.end()) distinct.push_back(spec);
  std::string yaml = absl::StrFormat(
      "name: %s\nscenario: [%s]\nscale: %s\nreplicates: %d\nseeds: {policy: paired, first: 1}\n"
      "design:\n  kind: list\n  points:\n",
      Quoted(name), absl::StrJoin(scenarios, ", "), scale, replicates);
  for (const std::string& spec : distinct) {
    for (const auto& [scenario, condition] : conditions) {
      std::string values = "scenario: " + scenario + ", model: " + Quoted(spec);
      for (const auto& [parameter, v] : condition) values += absl::StrFormat(", %s: %.17g", parameter, v);
      yaml += "    - {" + values + "}\n";
    }
  }
  return yaml;
}

std::vector<std::string> SignatureSpecYamls(const std::vector<SignatureRow>& rows,
                                            const std::vector<std::vector<std::string>>& models,
                                            const std::string& name, const std::string& scale,
                                            int replicates, int64_t max_jobs) {
  std::vector<std::pair<std::string, Condition>> conditions;
  for (const SignatureRow& r : rows) {
    if (std::find(conditions.begin(), conditions.end(), std::pair{r.scenario, r.condition}) ==
        conditions.end()) {
      conditions.emplace_back(r.scenario, r.condition);
    }
  }
  std::vector<std::string> distinct;
  for (const std::vector<std::string>& specs : models) {
    for (const std::string& spec : specs)
      if (std::find(distinct.begin(), distinct.end(), spec) == distinct.end()) distinct.push_back(spec);
  }
  const int64_t per_model = std::max<int64_t>(1, conditions.size() * replicates);
  const size_t per_sweep = static_cast<size_t>(std::max<int64_t>(1, max_jobs / per_model));
  const size_t sweeps = (distinct.size() + per_sweep - 1) / per_sweep;
  std::vector<std::string> out;
  for (size_t k = 0; k < distinct.size(); k += per_sweep) {
    const std::vector<std::string> part(distinct.begin() + k,
                                        distinct.begin() + std::min(distinct.size(), k + per_sweep));
    const std::string label =
        sweeps > 1 ? absl::StrFormat("%s (%d of %d)", name, out.size() + 1, sweeps) : name;
    out.push_back(ModelsAtRowsYaml(rows, part, label, scale, replicates));
  }
  return out;
}

namespace {

// Every done run's outcome by (model, scenario, condition).
using RunIndex = std::map<std::string, std::vector<dem::scenario::ScenarioOutcome>>;

RunIndex IndexRuns(const v1::JobList& jobs) {
  RunIndex runs;
  for (const v1::JobRecord& j : jobs.jobs()) {
    if (j.state() != v1::DONE) continue;
    Condition condition(j.spec().parameters().begin(), j.spec().parameters().end());
    runs[RunKey(j.spec().model_spec(), j.spec().scenario(), condition)].push_back(
        ToScenarioOutcome(j.result()));
  }
  return runs;
}

// The row's values over the runs of `model` at its condition; nullopt without runs.
std::optional<std::vector<double>> RowValues(const RunIndex& runs, const std::string& model,
                                             const SignatureRow& row) {
  const auto it = runs.find(RunKey(model, row.scenario, row.condition));
  if (it == runs.end()) return std::nullopt;
  std::vector<double> values;
  for (const dem::scenario::ScenarioOutcome& o : it->second)
    if (std::optional<double> v = dem::scenario::ObservableValue(o, row.observable))
      values.push_back(*v);
  return values;
}

}  // namespace

std::vector<double> MeansAt(const std::vector<SignatureRow>& rows, const std::string& model,
                            const v1::JobList& jobs) {
  const RunIndex runs = IndexRuns(jobs);
  std::vector<double> out;
  for (const SignatureRow& row : rows) {
    const std::optional<std::vector<double>> values = RowValues(runs, model, row);
    out.push_back(values && !values->empty() ? Summarise(*values).mean : kNaN);
  }
  return out;
}

absl::StatusOr<std::vector<Signature>> CollectSignatures(
    const std::vector<SignatureRow>& rows, const std::vector<Candidate>& candidates,
    const std::vector<RetuneKnob>& knobs, const std::vector<std::vector<std::string>>& models,
    const v1::JobList& jobs) {
  const RunIndex runs = IndexRuns(jobs);
  std::vector<Signature> out;
  for (size_t c = 0; c < candidates.size(); ++c) {
    Signature sig{candidates[c], knobs, SignatureDesign(candidates[c], knobs)};
    for (size_t p = 0; p < sig.points.size(); ++p) {
      SignaturePoint& point = sig.points[p];
      for (const SignatureRow& row : rows) {
        const std::optional<std::vector<double>> found = RowValues(runs, models[c][p], row);
        if (!found) {
          return absl::FailedPreconditionError(absl::StrFormat(
              "candidate %s: design point %d has no done run at %s", candidates[c].name, p + 1,
              row.Label()));
        }
        const std::vector<double>& values = *found;
        const MeanSd stats = Summarise(values);
        point.mean.push_back(values.empty() ? kNaN : stats.mean);
        point.se.push_back(values.size() > 1 ? stats.sd / std::sqrt(values.size()) : kNaN);
      }
    }
    out.push_back(std::move(sig));
  }
  return out;
}

}  // namespace crosscut
