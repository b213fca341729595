#include "client/report/calibration_report.h"

#include <algorithm>

#include "client/report/html_page.h"
#include "client/report/labels.h"
#include "client/report/svg_plot.h"
#include "fmt/format.h"

namespace crosscut::report {
namespace {

constexpr int kSteps = 21;  // points along each factor

// Coded position t in [-1, 1] of a factor's range, and back.
double Natural(const analysis::CalibrationFactor& f, double t) { return f.low + 0.5 * (t + 1.0) * (f.high - f.low); }
double Coded(const analysis::CalibrationFactor& f, double x) { return 2.0 * (x - f.low) / (f.high - f.low) - 1.0; }

// `value` of the point that moves factor k along its range, the others at `best`, one
// series per factor; the best solution's own point ringed.
template <class Value>
std::vector<PlotSeries> Sections(const analysis::CalibrationProblem& p, const std::vector<double>& best,
                                 Value value) {
  std::vector<PlotSeries> out;
  for (size_t k = 0; k < p.factors.size(); ++k) {
    PlotSeries s{fmt::format("{} ({})", p.factors[k].name, p.factors[k].symbol), {}};
    for (int i = 0; i < kSteps; ++i) {
      const double t = -1.0 + 2.0 * i / (kSteps - 1);
      std::vector<double> x = best;
      x[k] = Natural(p.factors[k], t);
      const double v = value(x);
      s.points.push_back({t, v, std::nan(""), "", fmt::format("{} = {:.3g}: {:.4g}", p.factors[k].name, x[k], v)});
    }
    s.points.push_back({Coded(p.factors[k], best[k]), value(best), std::nan(""), "the best solution",
                        fmt::format("best: {} = {:.3g}", p.factors[k].name, best[k])});
    // In x order, so that the line runs through the best point rather than back to it.
    std::stable_sort(s.points.begin(), s.points.end(),
                     [](const PlotPoint& a, const PlotPoint& b) { return a.x < b.x; });
    out.push_back(std::move(s));
  }
  return out;
}

std::string FactorRanges(const analysis::CalibrationProblem& p) {
  std::string out;
  for (const analysis::CalibrationFactor& f : p.factors)
    out += fmt::format("{}{} {} from {:g} to {:g}", out.empty() ? "" : "; ", f.symbol, f.name, f.low, f.high);
  return out;
}

Table SolutionsTable(const analysis::CalibrationProblem& p, const std::vector<analysis::Solution>& solutions) {
  Table t;
  t.columns = {"solution"};
  for (const analysis::CalibrationFactor& f : p.factors) t.columns.push_back(f.name);
  t.columns.push_back("composite D");
  for (const analysis::CalibrationResponse& r : p.responses)
    t.columns.push_back(fmt::format("{} (target {:g})", r.name, r.goal.target));
  int64_t k = 0;
  for (const analysis::Solution& s : solutions) {
    std::vector<Cell> row = {++k};
    for (double x : s.x) row.push_back(x);
    row.push_back(s.composite);
    for (double y : s.predicted) row.push_back(y);
    t.rows.push_back(row);
  }
  return t;
}

}  // namespace

std::string CalibrationHtml(const analysis::CalibrationProblem& p, const std::vector<analysis::Solution>& solutions,
                            const std::string& source, const std::string& generated_at) {
  HtmlPage page("Calibration: the fitted responses and the composite desirability");
  page.Provenance({{"equations", source},
                   {"factors", FactorRanges(p)},
                   {"solutions", std::to_string(solutions.size())},
                   {"report written", generated_at}});
  if (solutions.empty()) {
    page.Paragraph("No solution: the composite desirability is 0 everywhere in the box.");
    return page.Html();
  }
  const std::vector<double>& best = solutions.front().x;
  const std::string along = "factor position in its range (-1 low, +1 high)";
  for (size_t r = 0; r < p.responses.size(); ++r) {
    const analysis::CalibrationResponse& response = p.responses[r];
    LineChart chart;
    chart.id = "fig-response-" + response.name;
    chart.x_label = along;
    const size_t dot = response.name.find('.');
    chart.y_label = WithUnit(response.name, dot == std::string::npos ? "" : UnitOf(response.name.substr(0, dot), response.name.substr(dot + 1)));
    chart.flag_legend = "the best solution";
    chart.series = Sections(p, best, [&](const std::vector<double>& x) { return response.equation.Evaluate(x); });
    chart.y_bands = {{response.goal.low, response.goal.high, "desirable"}};
    chart.y_lines = {response.goal.target};
    chart.caption = fmt::format(
        "{}, the fitted equation along each factor with the others at the best solution; shaded: "
        "its goal's range {:g} to {:g}, dashed: the target {:g}.",
        response.name, response.goal.low, response.goal.high, response.goal.target);
    page.Heading(response.name);
    page.Figure(RenderLineChart(chart));
  }
  LineChart d;
  d.id = "fig-desirability";
  d.x_label = along;
  d.y_label = "composite desirability D";
  d.flag_legend = "the best solution";
  const std::vector<analysis::Goal> goals = p.Goals();
  const analysis::Predictor predict = p.Predict();
  d.series = Sections(p, best, [&](const std::vector<double>& x) { return analysis::CompositeDesirability(goals, predict(x)); });
  d.y_lines = {0.0, 1.0};
  d.caption = fmt::format("The composite desirability (Derringer-Suich) along each factor through the best solution, D = {:.4f}.",
                          solutions.front().composite);
  page.Heading("Composite desirability");
  page.Figure(RenderLineChart(d));
  page.TableOf(SolutionsTable(p, solutions), "The best distinct solutions, best first, with the predicted responses");
  return page.Html();
}

}  // namespace crosscut::report
