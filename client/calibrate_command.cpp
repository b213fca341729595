#include "client/calibrate_command.h"

#include <algorithm>
#include <cmath>
#include <ctime>
#include <fstream>
#include <iostream>
#include <map>
#include <set>
#include <sstream>

#include "client/analysis/design.h"
#include "client/analysis/desirability.h"
#include "client/analysis/equations.h"
#include "client/analysis/regression.h"
#include "client/format_option.h"
#include "client/report/calibration_report.h"
#include "client/scenario_commands.h"
#include "client/write_file.h"
#include "dem/model_spec.h"
#include "dem/scenarios/catalog.h"
#include "dem/scenarios/lab_tests.h"
#include "fmt/chrono.h"
#include "fmt/format.h"
#include "proto/unreachable.h"
#include "server/sweep_spec.h"

#ifndef CROSSCUT_DATA_DIR
#define CROSSCUT_DATA_DIR "data"
#endif

namespace crosscut {
namespace {

using analysis::CalibrationProblem;
using analysis::FactorRange;

const char* kPaperEquations = CROSSCUT_DATA_DIR "/calibration/paper.yaml";

absl::StatusOr<std::vector<FactorRange>> ParseFactors(const std::string& text) {
  std::vector<FactorRange> factors;
  std::stringstream items(text);
  std::string item;
  while (std::getline(items, item, ',')) {
    const size_t eq = item.find('='), colon = item.find(':');
    if (eq == std::string::npos || colon == std::string::npos || colon < eq) {
      return absl::InvalidArgumentError(fmt::format(
          "--factors: '{}' must read name=low:high, e.g. rolling_friction=0.1:0.9", item));
    }
    FactorRange f;
    f.name = item.substr(0, eq);
    try {
      f.low = std::stod(item.substr(eq + 1, colon - eq - 1));
      f.high = std::stod(item.substr(colon + 1));
    } catch (const std::exception&) {
      return absl::InvalidArgumentError(
          fmt::format("--factors: '{}': low and high must be numbers", item));
    }
    if (!(f.low < f.high)) {
      return absl::InvalidArgumentError(
          fmt::format("--factors: {}: low={} must be below high={}", f.name, f.low, f.high));
    }
    factors.push_back(f);
  }
  if (factors.empty()) return absl::InvalidArgumentError("--factors: name at least one factor");
  return factors;
}

std::vector<std::string> Split(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream items(text);
  std::string item;
  while (std::getline(items, item, ',')) {
    if (!item.empty()) out.push_back(item);
  }
  return out;
}

std::string Symbol(size_t k) { return std::string(1, static_cast<char>('A' + k)); }

}  // namespace

// The plan as a sweep spec: a list design over the factors, in every lab test.
namespace {

// The `ore:` block of a generated spec for --ore FILE; nothing for the paper's ore.
absl::StatusOr<std::string> OreEntry(const CalibrateCommands& c) {
  if (c.ore_path.empty()) return std::string();
  absl::StatusOr<dem::scenario::Ore> ore = dem::scenario::LoadOreFile(c.ore_path);
  if (!ore.ok()) return absl::InvalidArgumentError("--ore: " + std::string(ore.status().message()));
  return OreSpecEntry(*ore);
}

}  // namespace

absl::StatusOr<std::string> PlanYaml(const CalibrateCommands& c) {
  absl::StatusOr<std::vector<FactorRange>> factors = ParseFactors(c.factors);
  if (!factors.ok()) return factors.status();
  absl::StatusOr<analysis::DesignKind> kind = analysis::ParseDesignKind(c.design);
  if (!kind.ok()) return kind.status();
  analysis::DesignOptions options;
  options.kind = *kind;
  options.fraction = c.fraction;
  options.centre_points = c.centre_points;
  options.samples = c.samples;
  options.seed = c.seed;
  absl::StatusOr<std::vector<std::vector<double>>> runs = analysis::MakeDesign(*factors, options);
  if (!runs.ok()) return runs.status();
  const std::vector<std::string> tests = Split(c.tests);
  if (tests.empty()) return absl::InvalidArgumentError("--tests: name at least one lab test");
  const std::vector<std::string> lab_tests = dem::scenario::LabTestNames();
  for (const std::string& test : tests) {
    if (std::find(lab_tests.begin(), lab_tests.end(), test) == lab_tests.end()) {
      const std::string closest = dem::ClosestName(test, lab_tests);
      return absl::InvalidArgumentError(
          fmt::format("--tests: {} is not a lab test{} (lab tests: {})", test,
                      closest.empty() ? "" : fmt::format("; did you mean {}?", closest),
                      fmt::join(lab_tests, ", ")));
    }
    absl::StatusOr<std::vector<dem::scenario::ScenarioParameter>> parameters =
        dem::scenario::ScenarioParameters(test);
    std::vector<std::string> names;
    for (const auto& parameter : *parameters) names.push_back(parameter.name);
    for (const FactorRange& f : *factors) {
      if (std::find(names.begin(), names.end(), f.name) == names.end()) {
        const std::string closest = dem::ClosestName(f.name, names);
        return absl::InvalidArgumentError(fmt::format(
            "--factors: {} is not a parameter of {}{} (crosscut scenarios lists them)", f.name,
            test, closest.empty() ? "" : fmt::format("; did you mean {}?", closest)));
      }
    }
  }
  // Responses: angles one of the tests measures (the fit takes every angle; this checks
  // the ones the user means to calibrate against are there).
  std::vector<std::string> responses = Split(c.responses);
  if (responses.empty()) {
    for (const std::string& test : tests)
      for (const std::string& angle :
           dem::scenario::LabTestAngleNames(*dem::scenario::ParseLabTest(test)))
        responses.push_back(test + "." + angle + "_deg");
  }
  for (const std::string& response : responses) {
    const size_t dot = response.find('.');
    const std::string test = response.substr(0, dot);
    if (dot == std::string::npos || std::find(tests.begin(), tests.end(), test) == tests.end()) {
      return absl::InvalidArgumentError(
          fmt::format("--responses: {} must read test.observable with the test among --tests ({})",
                      response, fmt::join(tests, ", ")));
    }
    const std::vector<std::string> observed = *dem::scenario::ScenarioObservables(test);
    if (std::find(observed.begin(), observed.end(), response.substr(dot + 1)) == observed.end()) {
      return absl::InvalidArgumentError(
          fmt::format("--responses: {}: {} reports {}", response, test, fmt::join(observed, ", ")));
    }
  }
  // The model the fit will take: the design must have a distinct point per term.
  std::vector<std::string> symbols;
  for (size_t k = 0; k < factors->size(); ++k) symbols.push_back(Symbol(k));
  std::vector<analysis::Term> terms =
      analysis::FullInteractionModel(static_cast<int>(factors->size()));
  if (!c.model_form.empty()) {
    absl::StatusOr<std::vector<analysis::Term>> parsed =
        analysis::ParseModelForm(c.model_form, symbols);
    if (!parsed.ok()) return parsed.status();
    terms = *parsed;
  }
  std::set<std::vector<double>> distinct_points(runs->begin(), runs->end());
  std::vector<std::string> term_names;
  for (const analysis::Term& t : terms) term_names.push_back(t.Name(symbols));
  if (distinct_points.size() < terms.size()) {
    return absl::InvalidArgumentError(fmt::format(
        "--design {}: {} distinct points cannot estimate the {} terms of the model ({}); add "
        "--centre-points or levels, or name a smaller --model",
        c.design, distinct_points.size(), terms.size(), fmt::join(term_names, ", ")));
  }
  // What the fit will say of this design, replicates and all, before anything runs.
  std::vector<std::vector<double>> all_runs;
  for (int r = 0; r < c.replicates; ++r)
    all_runs.insert(all_runs.end(), runs->begin(), runs->end());
  absl::StatusOr<analysis::Fit> probe = analysis::FitLeastSquares(
      all_runs, std::vector<double>(all_runs.size(), 0.0), terms, symbols);
  std::string warnings;
  if (probe.ok()) {
    for (const std::string& w : probe->warnings) warnings += "# warning: " + w + "\n";
  }
  // Paired seeds give every point of a replicate the same fill, so the effects are
  // differences of like with like. A point the design repeats (centre points) would then
  // be the same run again and tell nothing; such a design takes distinct seeds.
  const bool repeats = distinct_points.size() < runs->size();
  std::string yaml = fmt::format(
      "# crosscut calibrate plan: {} design over {} factors, {} runs x {} replicates in {}\n"
      "# responses: {}\n# model: {}\n{}{}"
      "name: calibration ({} design, {})\n"
      "scenario: [{}]\n"
      "scale: {}\n"
      "replicates: {}\n"
      "seeds: {{policy: {}, first: {}}}\n"
      "design:\n  kind: list\n  points:\n",
      c.design, factors->size(), runs->size(), c.replicates, c.tests, fmt::join(responses, ", "),
      fmt::join(term_names, " + "), warnings,
      repeats ? "# the design repeats points (centre points): every run has its own seed\n" : "",
      c.design, c.scale, fmt::join(tests, ", "), c.scale, c.replicates,
      repeats ? "distinct" : "paired", c.seed);
  for (const std::vector<double>& x : *runs) {
    std::vector<std::string> values;
    for (size_t f = 0; f < x.size(); ++f)
      values.push_back(fmt::format("{}: {:.12g}", (*factors)[f].name, x[f]));
    yaml += fmt::format("    - {{{}}}\n", fmt::join(values, ", "));
  }
  absl::StatusOr<std::string> ore = OreEntry(c);
  if (!ore.ok()) return ore.status();
  return yaml + *ore;
}

namespace {

constexpr const char* kOreHelp =
    "ore file the lab tests fill with (docs/ores.md; default: the paper's)";

int Plan(CalibrateCommands& c) {
  absl::StatusOr<std::string> yaml = PlanYaml(c);
  if (!yaml.ok()) {
    std::cerr << "calibrate plan: " << yaml.status().message() << "\n";
    return 2;
  }
  if (c.print_only) {
    std::cout << *yaml;
    return 0;
  }
  absl::StatusOr<Client> client = Client::Connect(c.connection);
  if (!client.ok()) {
    std::cerr << client.status().message() << "\n";
    return 2;
  }
  int64_t id = 0;
  if (int rc = SubmitYaml(*client, *yaml, &id); rc != 0) return rc;
  std::cout << id << "\n";
  return 0;
}

// The observations of a calibration sweep: factor settings and per-response values.
struct Observations {
  std::vector<std::string> factor_names;
  std::vector<std::vector<double>> points;  // per response, aligned with values
  std::map<std::string, std::vector<std::vector<double>>> x;
  std::map<std::string, std::vector<double>> y;
  std::map<std::string, int> not_flowed;
};

absl::StatusOr<Observations> Collect(Client& client, int64_t sweep_id) {
  v1::SweepRef ref;
  ref.set_sweep_id(sweep_id);
  v1::JobList jobs;
  grpc::Status s = client.sweeps().ListJobs(client.Context().get(), ref, &jobs);
  if (!s.ok()) {
    const std::string why = s.error_code() == grpc::StatusCode::UNAVAILABLE
                                ? UnreachableServer(client.server(), s.error_message()) + "; " +
                                      StartServerHint(client.server())
                                : s.error_message();
    return absl::UnavailableError(fmt::format("calibrate fit: {}", why));
  }
  Observations o;
  // The factors are the parameters the design varies, in the order the level names them.
  std::map<std::string, std::set<double>> seen;
  for (const v1::JobRecord& j : jobs.jobs()) {
    for (const auto& [name, value] : j.spec().parameters()) seen[name].insert(value);
  }
  if (jobs.jobs_size() > 0) {
    std::stringstream level(jobs.jobs(0).level());
    std::string item;
    while (level >> item) {
      const std::string name = item.substr(0, item.find('='));
      if (seen.count(name) && seen[name].size() > 1) o.factor_names.push_back(name);
    }
  }
  if (o.factor_names.empty()) {
    return absl::FailedPreconditionError(fmt::format(
        "calibrate fit: sweep {} varies no parameter; is it a calibration plan?", sweep_id));
  }
  for (const v1::JobRecord& j : jobs.jobs()) {
    if (j.state() != v1::DONE) continue;
    std::vector<double> x;
    for (const std::string& f : o.factor_names) x.push_back(j.spec().parameters().at(f));
    for (const auto& [name, value] : j.result().observables()) {
      if (name.find("_spread_") != std::string::npos || name.rfind("_deg") != name.size() - 4)
        continue;
      const std::string response = j.spec().scenario() + "." + name;
      // A bed that did not flow has no angle of repose: recorded as missing.
      const bool flowed = j.result().diagnostics().flowed();
      o.x[response].push_back(x);
      o.y[response].push_back(flowed ? value : std::nan(""));
      if (!flowed) ++o.not_flowed[response];
    }
  }
  return o;
}

std::string Num(double v, int digits = 4) {
  return std::isfinite(v) ? fmt::format("{:.{}g}", v, digits) : "-";
}

int Fit(CalibrateCommands& c) {
  absl::StatusOr<Client> client = Client::Connect(c.connection);
  if (!client.ok()) {
    std::cerr << client.status().message() << "\n";
    return 2;
  }
  absl::StatusOr<Observations> o = Collect(*client, c.sweep_id);
  if (!o.ok()) {
    std::cerr << o.status().message() << "\n";
    return 1;
  }
  std::vector<std::string> symbols;
  for (size_t k = 0; k < o->factor_names.size(); ++k) symbols.push_back(Symbol(k));
  std::vector<analysis::Term> terms =
      analysis::FullInteractionModel(static_cast<int>(symbols.size()));
  if (!c.model_form.empty()) {
    absl::StatusOr<std::vector<analysis::Term>> parsed =
        analysis::ParseModelForm(c.model_form, symbols);
    if (!parsed.ok()) {
      std::cerr << "calibrate fit: " << parsed.status().message() << "\n";
      return 2;
    }
    terms = *parsed;
  }
  // Goals for the written equations: those of the same responses in the goals file, whose
  // every goal must be for a response of the sweep (the paper's file may hold more).
  std::vector<std::string> responses;
  for (const auto& [response, ys] : o->y) responses.push_back(response);
  absl::StatusOr<std::vector<analysis::Goal>> goals =
      c.goals_path.empty() ? analysis::LoadGoals(kPaperEquations)
                           : analysis::LoadGoals(c.goals_path, responses);
  if (!goals.ok() && !c.goals_path.empty()) {
    std::cerr << fmt::format("calibrate fit: --goals against the responses of sweep {}: {}\n",
                             c.sweep_id, std::string(goals.status().message()));
    return 2;
  }
  Table coefficients, summary;
  coefficients.columns = {"response", "term", "coefficient", "std_error", "t", "p"};
  summary.columns = {"response",      "runs",           "r_squared",
                     "adj_r_squared", "residual_sd",    "lack_of_fit_f",
                     "lack_of_fit_p", "pure_error_dof", "not_flowed"};
  std::string written = "# crosscut calibrate fit: regressions of sweep " +
                        std::to_string(c.sweep_id) + "\nfactors:\n";
  for (size_t k = 0; k < o->factor_names.size(); ++k) {
    double lo = 1e300, hi = -1e300;
    for (const auto& [response, xs] : o->x) {
      for (const auto& x : xs) {
        lo = std::min(lo, x[k]);
        hi = std::max(hi, x[k]);
      }
    }
    written += fmt::format("  - {{name: {}, symbol: {}, low: {}, high: {}}}\n", o->factor_names[k],
                           symbols[k], lo, hi);
  }
  written += "responses:\n";
  int fitted = 0;
  for (const auto& [response, ys] : o->y) {
    absl::StatusOr<analysis::Fit> fit =
        analysis::FitLeastSquares(o->x[response], ys, terms, symbols);
    if (!fit.ok()) {
      std::cerr << "calibrate fit: " << response << ": " << fit.status().message() << "\n";
      continue;
    }
    ++fitted;
    for (const analysis::Coefficient& k : fit->coefficients) {
      coefficients.rows.push_back({response, k.term,
                                   k.estimable ? Cell(k.value) : Cell(std::string("aliased")),
                                   k.standard_error, k.t, k.p});
    }
    summary.rows.push_back({response, int64_t(fit->observations), fit->r_squared,
                            fit->adjusted_r_squared, fit->residual_sd, fit->lack_of_fit_f,
                            fit->lack_of_fit_p, int64_t(fit->pure_error_dof),
                            int64_t(o->not_flowed[response])});
    for (const std::string& w : fit->warnings)
      std::cerr << "calibrate fit: " << response << ": " << w << "\n";
    analysis::Polynomial p;
    p.terms = terms;
    for (const analysis::Coefficient& k : fit->coefficients)
      p.coefficients.push_back(k.estimable ? k.value : 0.0);
    const analysis::Goal* goal = nullptr;
    if (goals.ok()) {
      for (const analysis::Goal& g : *goals) {
        if (g.response == response) goal = &g;
      }
    }
    written += fmt::format("  - name: {}\n    equation: \"{}\"\n", response, p.ToString(symbols));
    if (goal != nullptr) {
      written += fmt::format(
          "    low: {}\n    target: {}\n    high: {}\n    shape_below: {}\n    shape_above: "
          "{}\n    importance: {}\n",
          goal->low, goal->target, goal->high, goal->shape_below, goal->shape_above,
          goal->importance);
    } else {
      written += "    # no goal for this response in the goals file: give low, target, high\n";
    }
  }
  if (fitted == 0) {
    std::cerr << "calibrate fit: sweep " << c.sweep_id << " has no response to fit\n";
    return 1;
  }
  if (c.format == Format::kTable) {
    std::cout << "Regression per response (natural units; symbols: ";
    for (size_t k = 0; k < symbols.size(); ++k)
      std::cout << (k ? ", " : "") << symbols[k] << " = " << o->factor_names[k];
    std::cout << ")\n";
  }
  coefficients.Print(std::cout, c.format);
  if (c.format == Format::kTable) std::cout << "\n";
  summary.Print(std::cout, c.format);
  if (!c.write_path.empty()) {
    if (absl::Status w = WriteFileWhole(c.write_path, written, "calibrate fit: --write"); !w.ok()) {
      std::cerr << w.message() << "\n";
      return 1;
    }
    std::cerr << "calibrate fit: equations written to " << c.write_path
              << " (crosscut calibrate optimize --equations " << c.write_path << ")\n";
  }
  return 0;
}

absl::StatusOr<std::vector<analysis::Solution>> Solve(const CalibrateCommands& c,
                                                      CalibrationProblem* problem) {
  absl::StatusOr<CalibrationProblem> p = analysis::LoadCalibrationProblem(
      c.equations_path.empty() ? kPaperEquations : c.equations_path);
  if (!p.ok()) return p.status();
  *problem = *p;
  analysis::OptimizeOptions options;
  options.solutions = c.solutions;
  options.grid_points_per_factor = c.grid;
  return analysis::MaximiseDesirability(p->Predict(), p->Ranges(), p->Goals(), options);
}

int Optimize(CalibrateCommands& c) {
  CalibrationProblem problem;
  absl::StatusOr<std::vector<analysis::Solution>> solutions = Solve(c, &problem);
  if (!solutions.ok()) {
    std::cerr << "calibrate optimize: " << solutions.status().message() << "\n";
    return 2;
  }
  Table t;
  t.columns = {"solution"};
  for (const analysis::CalibrationFactor& f : problem.factors) t.columns.push_back(f.name);
  t.columns.push_back("composite_D");
  for (const analysis::CalibrationResponse& r : problem.responses) {
    t.columns.push_back(r.name + " (target " + Num(r.goal.target) + ")");
  }
  int64_t k = 1;
  for (const analysis::Solution& s : *solutions) {
    std::vector<Cell> row = {k++};
    for (double x : s.x) row.push_back(std::round(x * 1000) / 1000);
    row.push_back(std::round(s.composite * 10000) / 10000);
    for (double y : s.predicted) row.push_back(std::round(y * 100) / 100);
    t.rows.push_back(row);
  }
  if (c.format == Format::kTable) {
    std::cout << "Composite desirability (Derringer-Suich, target is best) maximised over the box: "
              << solutions->size() << " best distinct solutions with the predicted responses\n";
  }
  t.Print(std::cout, c.format);
  if (!c.report_path.empty()) {
    const std::string page = report::CalibrationHtml(
        problem, *solutions, c.equations_path.empty() ? kPaperEquations : c.equations_path,
        fmt::format("{:%Y-%m-%dT%H:%M:%SZ}", fmt::gmtime(std::time(nullptr))));
    if (absl::Status w = WriteFileWhole(c.report_path, page, "calibrate optimize: --report"); !w.ok()) {
      std::cerr << w.message() << "\n";
      return 1;
    }
    std::cerr << "calibrate optimize: its report: " << c.report_path << "\n";
  }
  return 0;
}

int Verify(CalibrateCommands& c) {
  CalibrationProblem problem;
  absl::StatusOr<std::vector<analysis::Solution>> solutions = Solve(c, &problem);
  if (!solutions.ok()) {
    std::cerr << "calibrate verify: " << solutions.status().message() << "\n";
    return 2;
  }
  std::set<std::string> tests;
  for (const analysis::CalibrationResponse& r : problem.responses)
    tests.insert(r.name.substr(0, r.name.find('.')));
  std::string yaml = fmt::format(
      "# crosscut calibrate verify: the {} best solutions in the lab tests\n"
      "name: calibration verify\nscenario: [{}]\nscale: {}\nreplicates: {}\nseeds: {{policy: "
      "paired, first: {}}}\n"
      "design:\n  kind: list\n  points:\n",
      solutions->size(), fmt::join(tests, ", "), c.scale, c.replicates, c.seed);
  for (const analysis::Solution& s : *solutions) {
    std::vector<std::string> values;
    for (size_t f = 0; f < s.x.size(); ++f)
      values.push_back(fmt::format("{}: {:.3f}", problem.factors[f].name, s.x[f]));
    yaml += fmt::format("    - {{{}}}\n", fmt::join(values, ", "));
  }
  absl::StatusOr<std::string> ore = OreEntry(c);
  if (!ore.ok()) {
    std::cerr << "calibrate verify: " << ore.status().message() << "\n";
    return 2;
  }
  yaml += *ore;
  absl::StatusOr<Client> client = Client::Connect(c.connection);
  if (!client.ok()) {
    std::cerr << client.status().message() << "\n";
    return 2;
  }
  int64_t id = 0;
  if (int rc = SubmitYaml(*client, yaml, &id); rc != 0) return rc;
  v1::SweepStatus last;
  const int watched = Watch(*client, id, {}, &last);
  v1::SweepRef ref;
  ref.set_sweep_id(id);
  v1::JobList jobs;
  grpc::Status s = client->sweeps().ListJobs(client->Context().get(), ref, &jobs);
  if (!s.ok()) return Fail("calibrate verify", s, client->server());
  Table t;
  t.columns = {"solution",  "parameters", "response", "target", "predicted",
               "simulated", "sd",         "n",        "flowed"};
  for (size_t k = 0; k < solutions->size(); ++k) {
    const analysis::Solution& sol = (*solutions)[k];
    std::vector<std::string> settings;
    for (size_t f = 0; f < sol.x.size(); ++f)
      settings.push_back(
          fmt::format("{}={:g}", problem.factors[f].name, std::round(sol.x[f] * 1000) / 1000));
    const std::string parameters = fmt::format("{}", fmt::join(settings, " "));
    for (size_t r = 0; r < problem.responses.size(); ++r) {
      const std::string& name = problem.responses[r].name;
      const std::string test = name.substr(0, name.find('.'));
      const std::string observable = name.substr(name.find('.') + 1);
      std::vector<double> values;
      bool flowed = true;
      for (const v1::JobRecord& j : jobs.jobs()) {
        if (j.spec().scenario() != test || j.state() != v1::DONE) continue;
        bool same = true;
        for (size_t f = 0; f < sol.x.size(); ++f) {
          same = same && std::abs(j.spec().parameters().at(problem.factors[f].name) -
                                  std::round(sol.x[f] * 1000) / 1000) < 1e-9;
        }
        if (!same) continue;
        flowed = flowed && j.result().diagnostics().flowed();
        const auto it = j.result().observables().find(observable);
        if (it != j.result().observables().end()) values.push_back(it->second);
      }
      double mean = 0, sd = 0;
      for (double v : values) mean += v / values.size();
      for (double v : values) sd += (v - mean) * (v - mean);
      sd = values.size() > 1 ? std::sqrt(sd / (values.size() - 1)) : std::nan("");
      t.rows.push_back({int64_t(k + 1), parameters, name, problem.responses[r].goal.target,
                        sol.predicted[r], values.empty() ? std::nan("") : mean, sd,
                        int64_t(values.size()), std::string(flowed ? "yes" : "NO: did not flow")});
    }
  }
  if (c.format == Format::kTable)
    std::cout
        << "Target, predicted and simulated responses of the best solutions (paper Table 7)\n";
  t.Print(std::cout, c.format);
  return watched;
}

}  // namespace

void AddCalibrateCommands(CLI::App& app, CalibrateCommands& c) {
  CLI::App* calibrate = app.add_subcommand(
      "calibrate", "the paper's calibration: plan, fit, optimize, verify (docs/calibration.md)");
  auto connection = [&c](CLI::App* sub) {
    sub->add_option("--server", c.connection.server, "server address host:port")
        ->capture_default_str();
    sub->add_option("--token-file", c.connection.token_file,
                    "file holding the server's bearer token");
    sub->add_option("--tls-ca", c.connection.tls_ca,
                    "PEM of the CA of the server's certificate (TLS on)");
  };
  c.plan = calibrate->add_subcommand(
      "plan", "a design over the contact parameters in the lab tests, submitted as one sweep");
  c.plan->add_option("--factors", c.factors, "name=low:high,... (default: the paper's Table 1)")
      ->capture_default_str();
  c.plan->add_option("--design", c.design, "full (2^k factorial), fractional (2^(k-p)) or lhs")
      ->capture_default_str();
  c.plan->add_option("--fraction", c.fraction, "p of a 2^(k-p) fractional factorial")
      ->capture_default_str();
  c.plan->add_option("--centre-points", c.centre_points, "runs at the centre of the box")
      ->capture_default_str();
  c.plan->add_option("--samples", c.samples, "Latin hypercube runs")->capture_default_str();
  c.plan->add_option("--replicates", c.replicates, "replicates of every run")
      ->capture_default_str();
  c.plan->add_option("--tests", c.tests, "lab tests, comma separated")->capture_default_str();
  c.plan->add_option("--responses", c.responses,
                     "test.observable,... to calibrate against (default: every angle the tests "
                     "measure, the paper's Table 3)");
  c.plan->add_option("--model", c.model_form,
                     "the model the fit will take, checked against the design (default: every "
                     "interaction)");
  c.plan->add_option("--scale", c.scale, "tiny, smoke, standard or paper")->capture_default_str();
  AddSeedOption(c.plan, &c.seed,
                "first seed (paired over the design; distinct when it repeats points)");
  c.plan->add_option("--ore", c.ore_path, kOreHelp)->type_name("FILE");
  c.plan->add_flag("--print", c.print_only, "print the sweep spec instead of submitting it");
  connection(c.plan);
  c.fit =
      calibrate->add_subcommand("fit", "least squares of every response of a calibration sweep");
  c.fit->add_option("sweep", c.sweep_id, "the plan's sweep id")
      ->required()
      ->check(CLI::PositiveNumber);
  c.fit->add_option("--model", c.model_form,
                    "model form, e.g. \"A + B + C + A*B\" (default: every interaction)");
  c.fit->add_option("--goals", c.goals_path,
                    "goals file (responses: name, low, target, high; an equations file also "
                    "serves) whose targets and limits the written file takes (default: the "
                    "paper's Table 5)");
  c.fit->add_option("--write", c.write_path,
                    "write the fitted equations with their goals, for optimize");
  connection(c.fit);
  AddFormatOption(c.fit, &c.format);
  c.optimize = calibrate->add_subcommand(
      "optimize", "the k best distinct maxima of the composite desirability over the box");
  c.optimize->add_option("--equations", c.equations_path,
                         "equations file (default: the paper's Eqs. 2-5 and Table 5)");
  c.optimize->add_option("--solutions", c.solutions, "solutions to print")
      ->check(CLI::Range(1, 20))
      ->capture_default_str();
  c.optimize->add_option("--grid", c.grid, "grid points per factor of the global search")
      ->check(CLI::Range(2, 401))
      ->capture_default_str();
  c.optimize->add_option("--report", c.report_path,
                         "write the calibration's HTML page here: each response and D along each "
                         "factor through the best solution (docs/report.md)");
  AddFormatOption(c.optimize, &c.format);
  c.verify = calibrate->add_subcommand(
      "verify", "simulate the best solutions and set them against target and prediction");
  c.verify->add_option("--equations", c.equations_path, "equations file (default: the paper's)");
  c.verify->add_option("--solutions", c.solutions, "solutions to simulate")
      ->check(CLI::Range(1, 20))
      ->capture_default_str();
  c.verify->add_option("--scale", c.scale, "tiny, smoke, standard or paper")->capture_default_str();
  c.verify->add_option("--replicates", c.replicates, "replicates per solution and test")
      ->capture_default_str();
  c.verify->add_option("--ore", c.ore_path, kOreHelp)->type_name("FILE");
  connection(c.verify);
  AddFormatOption(c.verify, &c.format);
}

int RunCalibrateCommand(CalibrateCommands& c) {
  if (c.plan->parsed()) return Plan(c);
  if (c.fit->parsed()) return Fit(c);
  if (c.optimize->parsed()) return Optimize(c);
  if (c.verify->parsed()) return Verify(c);
  return -1;
}

}  // namespace crosscut
