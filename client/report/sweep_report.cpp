#include "client/report/sweep_report.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <map>
#include <set>

#include "client/extraction_se.h"
#include "client/fse_free_cells.h"
#include "client/report/html_page.h"
#include "client/report/labels.h"
#include "client/report/svg_plot.h"
#include "client/summary_stats.h"
#include "dem/scenarios/catalog.h"
#include "fmt/format.h"

namespace crosscut::report {
namespace {

// Gy's design rules as the region of a swept parameter where they hold (paper section 1).
struct Rule {
  const char* parameter;
  double lo, hi;  // where the rule holds; d_max-relative bounds are scaled below
  bool per_dmax;
  const char* label;
};

const std::vector<Rule>& GyRules() {
  static const std::vector<Rule> rules = {
      {"aperture_mm", 3.0, INFINITY, true, "Gy: aperture >= 3 d_max"},
      {"velocity_cm_s", -INFINITY, 60.0, false, "Gy: cutter speed <= 0.6 m/s"},
      // The internal friction angle the paper measured in its shear box (Table 3).
      {"cutter_angle_deg", 59.0, INFINITY, false,
       "above the internal friction angle, 59 deg (paper Table 3)"},
  };
  return rules;
}

// A level as a number, or NaN (a design point "a=1 b=2", a model).
double LevelValue(const std::string& level) {
  char* end = nullptr;
  const double v = std::strtod(level.c_str(), &end);
  return end != level.c_str() && *end == '\0' && std::isfinite(v) ? v : std::nan("");
}

// The swept parameters in the sweep's order, each with its levels in that order.
template <class Cells>
std::vector<std::pair<std::string, std::vector<std::string>>> ParametersOf(const Cells& cells) {
  std::vector<std::pair<std::string, std::vector<std::string>>> out;
  for (const auto& c : cells) {
    auto it = std::find_if(out.begin(), out.end(), [&](const auto& p) { return p.first == c.parameter(); });
    if (it == out.end()) it = out.insert(out.end(), {c.parameter(), {}});
    if (std::find(it->second.begin(), it->second.end(), c.level()) == it->second.end())
      it->second.push_back(c.level());
  }
  return out;
}

// Where each level sits on the x axis: its value, or its index when any is not a number.
std::vector<double> Positions(const std::vector<std::string>& levels, bool* categorical) {
  std::vector<double> x;
  *categorical = false;
  for (const std::string& l : levels) {
    x.push_back(LevelValue(l));
    *categorical = *categorical || std::isnan(x.back());
  }
  if (*categorical) {
    for (size_t i = 0; i < x.size(); ++i) x[i] = double(i);
  }
  return x;
}

// A swept parameter with its unit, as the scenario lists it.
std::string AxisLabel(const std::string& parameter, const std::string& scenario = "cutter") {
  static const std::map<std::string, std::string> names = {
      {"aperture_mm", "aperture (mm)"},          {"velocity_cm_s", "cutter speed (cm/s)"},
      {"cutter_angle_deg", "cutter angle (deg)"}, {"edge_angle_deg", "edge angle (deg)"},
      {"feed_t_h", "feed rate (t/h)"},            {"design", "design point"}};
  if (const auto it = names.find(parameter); it != names.end()) return it->second;
  if (absl::StatusOr<std::vector<dem::scenario::ScenarioParameter>> known =
          dem::scenario::ScenarioParameters(scenario);
      known.ok()) {
    for (const auto& p : *known)
      if (p.name == parameter) return WithUnit(parameter, p.unit);
  }
  return parameter;
}

// Flags per (parameter, level): the runs that were obstructed or overflowed.
std::map<std::pair<std::string, std::string>, std::string> RunFlags(const v1::JobList& jobs) {
  std::map<std::pair<std::string, std::string>, std::pair<int, int>> counts;  // obstructed, overflowed
  std::map<std::pair<std::string, std::string>, int> runs;
  for (const v1::JobRecord& j : jobs.jobs()) {
    if (j.state() != v1::DONE) continue;
    const auto key = std::pair(j.parameter(), j.level());
    ++runs[key];
    counts[key].first += j.result().diagnostics().obstructed() ? 1 : 0;
    counts[key].second += j.result().diagnostics().overflowed() ? 1 : 0;
  }
  std::map<std::pair<std::string, std::string>, std::string> flags;
  for (const auto& [key, c] : counts) {
    std::string flag;
    if (c.first > 0) flag = fmt::format("obstructed in {} of {} runs", c.first, runs[key]);
    if (c.second > 0)
      flag += fmt::format("{}overflowed in {} of {} runs", flag.empty() ? "" : "; ", c.second, runs[key]);
    if (!flag.empty()) flags[key] = flag;
  }
  return flags;
}

double LargestDiameter(const v1::ExtractionTable& t) {
  double d = 0.0;
  for (const v1::ExtractionCell& c : t.cells()) d = std::max(d, c.diameter_mm());
  return d;
}

void AddGyBands(const std::string& parameter, double d_max, LineChart* chart) {
  for (const Rule& r : GyRules()) {
    if (parameter != r.parameter) continue;
    const double scale = r.per_dmax ? d_max : 1.0;
    chart->bands.push_back({r.lo * scale, r.hi * scale,
                            r.per_dmax ? fmt::format("{} ({:g} mm)", r.label, r.lo * d_max) : r.label});
  }
}

// A chart of a cutter figure against `parameter`'s levels: its id, its x axis (the levels'
// values, or the levels as categories when one is not a number) and where each level sits.
LineChart ChartAgainst(const std::string& figure, const std::string& parameter,
                       const std::vector<std::string>& levels, const std::string& y_label,
                       std::vector<double>* x, bool* categorical) {
  LineChart chart;
  chart.id = "fig-" + figure + "-" + parameter;
  *x = Positions(levels, categorical);
  if (*categorical) chart.x_categories = levels;
  chart.x_label = AxisLabel(parameter);
  chart.y_label = y_label;
  return chart;
}

LineChart ExtractionChart(const SweepData& s, const std::string& parameter,
                          const std::vector<std::string>& levels) {
  std::vector<double> x;
  bool categorical = false;
  LineChart chart = ChartAgainst("extraction", parameter, levels, "extraction, paper Eq. 1 (%)", &x, &categorical);
  chart.y_lines = {100.0};
  const auto flags = RunFlags(s.jobs);
  std::map<double, PlotSeries> by_group;
  const std::vector<double> errors = ExtractionStandardErrors(s.extraction);
  for (int cell = 0; cell < s.extraction.cells_size(); ++cell) {
    const v1::ExtractionCell& c = s.extraction.cells(cell);
    if (c.parameter() != parameter) continue;
    const size_t i = std::find(levels.begin(), levels.end(), c.level()) - levels.begin();
    PlotSeries& series = by_group[c.diameter_mm()];
    series.name = fmt::format("{:g} mm", c.diameter_mm());
    const double se = errors[cell];
    const auto flag = flags.find({parameter, c.level()});
    series.points.push_back({x[i], c.mean_pct(), se, flag != flags.end() ? flag->second : "",
                             fmt::format("{:g} mm at {}: {:.1f} % +/- {:.1f} (SE, n = {}; {} lot particles)",
                                         c.diameter_mm(), c.level(), c.mean_pct(), se, c.n(), c.lot_count())});
  }
  for (auto& [d, series] : by_group) chart.series.push_back(std::move(series));
  if (!categorical) AddGyBands(parameter, LargestDiameter(s.extraction), &chart);
  chart.caption = fmt::format(
      "Extraction of each size group against {}, mean +/- SE over the replicates; 100 % is a "
      "correct cutter. Shaded: where Gy's rule holds. Ringed: a level with obstructed or "
      "overflowing runs.",
      AxisLabel(parameter));
  return chart;
}

// Eq. 1 without the fundamental sampling error (docs/cutter.md), pooled per level from the
// runs' mouth counts; no series for levels whose runs predate the fed mass (schema 5).
LineChart FseFreeChart(const SweepData& s, const std::string& parameter,
                       const std::vector<std::string>& levels,
                       const std::map<FseFreeKey, FseFreeCell>& cells) {
  std::vector<double> x;
  bool categorical = false;
  LineChart chart = ChartAgainst("fse-free", parameter, levels,
                                 "extraction without the FSE (%)", &x, &categorical);
  chart.y_lines = {100.0};
  std::map<double, PlotSeries> by_group;
  for (const auto& [key, cell] : cells) {
    const auto& [cell_parameter, level, diameter] = key;
    if (cell_parameter != parameter || !std::isfinite(cell.pct)) continue;
    const size_t i = std::find(levels.begin(), levels.end(), level) - levels.begin();
    if (i == levels.size()) continue;
    PlotSeries& series = by_group[diameter];
    series.name = fmt::format("{:g} mm", diameter);
    series.points.push_back(
        {x[i], cell.pct, cell.se_pct, "",
         fmt::format("{:g} mm at {}: {:.1f} % +/- {:.1f} ({} SE, n = {}; {} ballistic particles)",
                     diameter, level, cell.pct, cell.se_pct, cell.se_basis, cell.n,
                     cell.ballistic_count)});
  }
  for (auto& [d, series] : by_group) {
    std::sort(series.points.begin(), series.points.end(),
              [](const PlotPoint& a, const PlotPoint& b) { return a.x < b.x; });
    chart.series.push_back(std::move(series));
  }
  if (!categorical) AddGyBands(parameter, LargestDiameter(s.extraction), &chart);
  chart.caption = fmt::format(
      "Eq. 1 on an ideally mixed increment: of what headed between the lips, what the cutter "
      "kept, set against the stream's composition, so the chance of which coarse particles fell "
      "in the increment (Gy's fundamental sampling error) is taken out; +/- the larger of its "
      "counting and between-run SE. 100 % is a correct cutter, against {}.",
      AxisLabel(parameter));
  return chart;
}

LineChart BiasChart(const SweepData& s, const std::string& parameter,
                    const std::vector<std::string>& levels) {
  std::vector<double> x;
  bool categorical = false;
  LineChart chart = ChartAgainst("bias", parameter, levels, "grade bias (%)", &x, &categorical);
  chart.y_lines = {0.0};
  PlotSeries series{"bias, 95 % CI", {}};
  for (const v1::BiasRow& r : s.bias.rows()) {
    if (r.parameter() != parameter) continue;
    const size_t i = std::find(levels.begin(), levels.end(), r.level()) - levels.begin();
    const double half = r.n() > 1 && std::isfinite(r.bias_sd_pct())
                            ? StudentT95(int(r.n())) * r.bias_sd_pct() / std::sqrt(double(r.n()))
                            : std::nan("");
    series.points.push_back({x[i], r.bias_mean_pct(), half, "",
                             fmt::format("{}: {:+.2f} % (95 % CI +/- {:.2f}, n = {})", r.level(),
                                         r.bias_mean_pct(), half, r.n())});
  }
  chart.series = {series};
  if (!categorical) AddGyBands(parameter, LargestDiameter(s.extraction), &chart);
  chart.caption = "Gold grade bias of the sample, (sample - lot) / lot, with its 95 % confidence interval (paper Table 8).";
  return chart;
}

LineChart DelimitationChart(const SweepData& s, const std::string& parameter,
                            const std::vector<std::string>& levels) {
  std::vector<double> x;
  bool categorical = false;
  LineChart chart = ChartAgainst("delimitation", parameter, levels, "delimitation (%)", &x, &categorical);
  chart.y_lines = {100.0};
  std::map<double, PlotSeries> by_group;
  for (const v1::DelimitationCell& c : s.delimitation.cells()) {
    if (c.parameter() != parameter) continue;
    const size_t i = std::find(levels.begin(), levels.end(), c.level()) - levels.begin();
    PlotSeries& series = by_group[c.diameter_mm()];
    series.name = fmt::format("{:g} mm", c.diameter_mm());
    series.points.push_back({x[i], c.delimitation_pct(), std::nan(""), "",
                             fmt::format("{:g} mm at {}: delimited {:.0f} %, retained {:.0f} %",
                                         c.diameter_mm(), c.level(), c.delimitation_pct(), c.retention_pct())});
  }
  for (auto& [d, series] : by_group) chart.series.push_back(std::move(series));
  chart.caption =
      "Gy's delimitation: what passed between the lips of the ideal increment, per size group, "
      "pooled over the replicates (the table gives what the cutter retained of it).";
  return chart;
}

std::vector<std::pair<std::string, std::string>> ProvenanceOf(const SweepData& s) {
  std::set<std::string> models, kernels;
  uint64_t first_seed = UINT64_MAX, last_seed = 0;
  double wall = 0.0;
  for (const v1::JobRecord& j : s.jobs.jobs()) {
    if (j.state() != v1::DONE) continue;
    models.insert(j.spec().model_spec().empty() ? "the paper's (Solution 2)" : j.spec().model_spec());
    kernels.insert(j.result().kernel_version());
    first_seed = std::min<uint64_t>(first_seed, j.spec().seed());
    last_seed = std::max<uint64_t>(last_seed, j.spec().seed());
    wall += j.result().diagnostics().wall_seconds();
  }
  auto join = [](const std::set<std::string>& v) {
    std::string out;
    for (const std::string& s : v) out += (out.empty() ? "" : "; ") + s;
    return out.empty() ? std::string("-") : out;
  };
  const v1::SweepStatus& st = s.status;
  return {{"sweep", fmt::format("{} ({})", st.sweep_id(), st.name())},
          {"scenario", st.scenario()},
          {"scale", st.scale()},
          {"jobs", fmt::format("{} done, {} failed, {} cancelled of {}", st.done(), st.failed(),
                               st.cancelled(), st.jobs())},
          {"model", join(models)},
          {"seeds", first_seed <= last_seed ? fmt::format("{} to {}", first_seed, last_seed) : "-"},
          {"kernel version (version+commit)", join(kernels)},
          {"wall time of the runs", fmt::format("{:.1f} s (summed over the jobs)", wall)},
          {"submitted", st.created_at()},
          {"report written", s.generated_at}};
}

Table ExtractionTableOf(const SweepData& s) {
  Table t;
  t.columns = {"parameter", "level", "group (mm)", "extraction (%)", "sd (%)", "n", "lot particles", "sample particles"};
  for (const v1::ExtractionCell& c : s.extraction.cells()) {
    t.rows.push_back({c.parameter(), c.level(), c.diameter_mm(), c.mean_pct(), c.sd_pct(), c.n(),
                      c.lot_count(), c.sample_count()});
  }
  return t;
}

Table BiasTableOf(const SweepData& s) {
  Table t;
  t.columns = {"parameter", "level", "lot (g/t)", "sample (g/t)", "bias (%)", "sd (%)", "n"};
  for (const v1::BiasRow& r : s.bias.rows()) {
    t.rows.push_back({r.parameter(), r.level(), r.lot_grade_g_t(), r.sample_grade_g_t(),
                      r.bias_mean_pct(), r.bias_sd_pct(), r.n()});
  }
  return t;
}

Table DelimitationTableOf(const SweepData& s) {
  Table t;
  t.columns = {"parameter", "level", "group (mm)", "delimitation (%)", "retention (%)", "ballistic", "delimited", "n"};
  for (const v1::DelimitationCell& c : s.delimitation.cells()) {
    t.rows.push_back({c.parameter(), c.level(), c.diameter_mm(), c.delimitation_pct(),
                      c.retention_pct(), c.ballistic_count(), c.delimited_count(), c.n()});
  }
  return t;
}

}  // namespace

std::string CutterSweepHtml(const SweepData& s) {
  HtmlPage page(fmt::format("Sweep {}: {} (cutter, {} scale)", s.status.sweep_id(), s.status.name(), s.status.scale()));
  page.Provenance(ProvenanceOf(s));
  const std::map<FseFreeKey, FseFreeCell> fse_free = FseFreeByLevel(s.jobs);
  for (const auto& [parameter, levels] : ParametersOf(s.extraction.cells())) {
    page.Heading(fmt::format("Extraction against {}", AxisLabel(parameter)));
    page.Figure(RenderLineChart(ExtractionChart(s, parameter, levels)));
    LineChart without_fse = FseFreeChart(s, parameter, levels, fse_free);
    if (!without_fse.series.empty()) page.Figure(RenderLineChart(without_fse));
    page.Figure(RenderLineChart(BiasChart(s, parameter, levels)));
    page.Figure(RenderLineChart(DelimitationChart(s, parameter, levels)));
  }
  page.Heading("Tables");
  page.TableOf(ExtractionTableOf(s), "Extraction (paper Eq. 1) per size group, mean and sd over the replicates");
  page.TableOf(BiasTableOf(s), "Grade bias (paper Table 8)");
  page.TableOf(DelimitationTableOf(s), "Delimitation and retention (Gy), pooled over the replicates");
  return page.Html();
}

std::string ObservablesSweepHtml(const SweepData& s) {
  // (parameter, level) -> observable -> values over the replicates, in the sweep's order.
  std::vector<std::pair<std::string, std::vector<std::string>>> parameters;
  std::vector<std::string> observables;
  std::map<std::tuple<std::string, std::string, std::string>, std::vector<double>> values;
  for (const v1::JobRecord& j : s.jobs.jobs()) {
    if (j.state() != v1::DONE) continue;
    auto it = std::find_if(parameters.begin(), parameters.end(), [&](const auto& p) { return p.first == j.parameter(); });
    if (it == parameters.end()) it = parameters.insert(parameters.end(), {j.parameter(), {}});
    if (std::find(it->second.begin(), it->second.end(), j.level()) == it->second.end()) it->second.push_back(j.level());
    const std::map<std::string, double> sorted(j.result().observables().begin(), j.result().observables().end());
    for (const auto& [name, v] : sorted) {
      if (std::find(observables.begin(), observables.end(), name) == observables.end()) observables.push_back(name);
      values[{j.parameter(), j.level(), name}].push_back(v);
    }
  }
  HtmlPage page(fmt::format("Sweep {}: {} ({}, {} scale)", s.status.sweep_id(), s.status.name(), s.status.scenario(), s.status.scale()));
  page.Provenance(ProvenanceOf(s));
  Table t;
  t.columns = {"parameter", "level", "observable", "mean", "sd", "n"};
  for (const std::string& observable : observables) {
    LineChart chart;
    chart.id = "fig-response-" + observable;
    chart.y_label = WithUnit(observable, UnitOf(s.status.scenario(), observable));
    chart.caption = fmt::format("{} against each swept parameter, mean +/- SE over the replicates.", observable);
    for (const auto& [parameter, levels] : parameters) {
      bool categorical = false;
      const std::vector<double> x = Positions(levels, &categorical);
      if (categorical) chart.x_categories = levels;
      chart.x_label = parameters.size() == 1 ? AxisLabel(parameter, s.status.scenario()) : "level";
      PlotSeries series{parameter, {}};
      for (size_t i = 0; i < levels.size(); ++i) {
        const auto found = values.find({parameter, levels[i], observable});
        if (found == values.end()) continue;
        const MeanSd m = Summarise(found->second);
        const size_t n = found->second.size();
        const double se = n > 1 ? m.sd / std::sqrt(double(n)) : std::nan("");
        series.points.push_back({x[i], m.mean, se, "", fmt::format("{} = {}: {:.4g} +/- {:.2g} (SE, n = {})", parameter, levels[i], m.mean, se, n)});
        t.rows.push_back({parameter, levels[i], observable, m.mean, n > 1 ? m.sd : std::nan(""), int64_t(n)});
      }
      chart.series.push_back(std::move(series));
    }
    page.Heading(observable);
    page.Figure(RenderLineChart(chart));
  }
  page.Heading("Table");
  page.TableOf(t, "Observables per level, mean and sd over the replicates");
  return page.Html();
}

}  // namespace crosscut::report
