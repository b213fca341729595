#include "client/report/loop_report.h"

#include <algorithm>
#include <cmath>
#include <map>

#include "client/report/html_page.h"
#include "client/report/labels.h"
#include "client/report/svg_plot.h"
#include "fmt/format.h"

namespace crosscut::report {
namespace {

std::string RowLabel(const v1::ComparisonRow& r) {
  return r.condition().empty() ? r.scenario() : r.scenario() + " " + r.condition();
}

// Each row's z in the set's order, a dot per row, with the band |z| <= 2.
LineChart ZChart(const v1::Comparison& c) {
  LineChart chart;
  chart.id = "fig-z";
  chart.lines = false;
  chart.x_label = "row of the measurement set";
  chart.y_label = "z = (predicted - measured) / sqrt(u^2 + SE^2)";
  chart.y_lines = {0.0};
  chart.y_bands = {{-2.0, 2.0, "|z| <= 2"}};
  chart.flag_legend = "|z| > 2";
  std::map<std::string, size_t> series_of;
  for (int i = 0; i < c.rows_size(); ++i) {
    const v1::ComparisonRow& r = c.rows(i);
    const std::string name = r.scenario() + "." + r.observable();
    if (!series_of.count(name)) {
      series_of[name] = chart.series.size();
      chart.series.push_back({name, {}});
    }
    chart.series[series_of[name]].points.push_back(
        {double(i + 1), r.z(), std::nan(""), std::abs(r.z()) > 2.0 ? "beyond 2 sigma" : "",
         fmt::format("row {}: {} {}: z = {:+.2f}", i + 1, RowLabel(r), r.observable(), r.z())});
  }
  chart.caption = fmt::format(
      "Each row's z, coloured by observable; the shaded band is |z| <= 2. chi^2 = {:.4g} over {} "
      "rows: chi^2/dof = {:.4g}.",
      c.chi2(), c.dof(), c.dof() > 0 ? c.chi2() / c.dof() : std::nan(""));
  return chart;
}

// One observable's rows: measured +/- u and predicted +/- SE at each condition.
LineChart MeasuredChart(const v1::Comparison& c, const std::string& observable) {
  LineChart chart;
  chart.id = "fig-measured-" + observable;
  chart.lines = false;
  chart.flag_legend = "|z| > 2";
  chart.x_label = "condition";
  PlotSeries measured{"measured +/- u", {}}, predicted{"predicted +/- SE", {}};
  for (const v1::ComparisonRow& r : c.rows()) {
    if (r.scenario() + "." + r.observable() != observable) continue;
    chart.y_label = WithUnit(observable, UnitOf(r.scenario(), r.observable()));
    const double x = double(chart.x_categories.size());
    chart.x_categories.push_back(r.condition().empty() ? "-" : r.condition());
    measured.points.push_back({x - 0.08, r.measured(), r.u(), "", fmt::format("{}: measured {:.4g} +/- {:.2g}", RowLabel(r), r.measured(), r.u())});
    predicted.points.push_back({x + 0.08, r.predicted(), r.se(), std::abs(r.z()) > 2.0 ? "beyond 2 sigma" : "",
                                fmt::format("{}: predicted {:.4g} +/- {:.2g} (z = {:+.2f})", RowLabel(r), r.predicted(), r.se(), r.z())});
  }
  chart.series = {measured, predicted};
  chart.caption = fmt::format("{}: measured (with its uncertainty u = sd / sqrt(repeats)) and predicted (with the replicates' SE) at each condition.", observable);
  return chart;
}

Table RowsTable(const v1::Comparison& c) {
  Table t;
  t.columns = {"scenario", "condition", "observable", "measured", "u", "predicted", "SE", "n", "z"};
  for (const v1::ComparisonRow& r : c.rows()) {
    t.rows.push_back({r.scenario(), r.condition(), r.observable(), r.measured(), r.u(), r.predicted(), r.se(), r.n(), r.z()});
  }
  return t;
}

}  // namespace

std::string ComparisonHtml(const v1::Comparison& c, const std::string& generated_at) {
  HtmlPage page(fmt::format("Comparison {}: model '{}' against '{}' ({} scale)", c.id(), c.model(), c.measurement_set(), c.scale()));
  page.Provenance({{"comparison", std::to_string(c.id())},
                   {"model version", c.model()},
                   {"measurement set", c.measurement_set()},
                   {"scale", c.scale()},
                   {"replicates", fmt::format("{} (paired seeds 1 to {})", c.replicates(), c.replicates())},
                   {"kernel version (version+commit)", c.kernel_version()},
                   {"sweep", c.sweep_id() > 0 ? std::to_string(c.sweep_id()) : "-"},
                   {"compared", c.created_at()},
                   {"report written", generated_at}});
  page.Heading("Every row's z");
  page.Figure(RenderLineChart(ZChart(c)));
  std::vector<std::string> observables;
  for (const v1::ComparisonRow& r : c.rows()) {
    const std::string name = r.scenario() + "." + r.observable();
    if (std::find(observables.begin(), observables.end(), name) == observables.end()) observables.push_back(name);
  }
  for (const std::string& o : observables) {
    page.Heading(o);
    page.Figure(RenderLineChart(MeasuredChart(c, o)));
  }
  page.Heading("Rows");
  page.TableOf(RowsTable(c), "Measured against predicted, row by row");
  return page.Html();
}

std::string HistoryHtml(const v1::ComparisonList& list, const std::string& set, const std::string& generated_at) {
  HtmlPage page(set.empty() ? "History: chi^2/dof per model version" : "History against '" + set + "'");
  LineChart chart;
  chart.id = "fig-history";
  chart.log_y = true;
  chart.x_label = "comparison, oldest model version first";
  chart.y_label = "chi^2/dof (log)";
  chart.y_lines = {1.0};
  std::map<std::string, size_t> series_of;
  Table t;
  t.columns = {"comparison", "model", "parent", "measurements", "scale", "chi2/dof", "dof", "kernel", "compared"};
  for (const v1::Comparison& c : list.comparisons()) {
    const double per_dof = c.dof() > 0 ? c.chi2() / c.dof() : std::nan("");
    if (!series_of.count(c.measurement_set())) {
      series_of[c.measurement_set()] = chart.series.size();
      chart.series.push_back({c.measurement_set(), {}});
    }
    const double x = double(chart.x_categories.size());
    chart.x_categories.push_back(c.model());
    chart.series[series_of[c.measurement_set()]].points.push_back(
        {x, per_dof, std::nan(""), "", fmt::format("{} on {}: chi^2/dof {:.4g} ({})", c.model(), c.measurement_set(), per_dof, c.created_at())});
    t.rows.push_back({c.id(), c.model(), c.has_parent() ? c.parent() : "-", c.measurement_set(), c.scale(), per_dof, c.dof(), c.kernel_version(), c.created_at()});
  }
  chart.caption = "chi^2/dof of every comparison, one line per measurement set, model versions in the order they were made; 1 is a model within the noise.";
  page.Provenance({{"measurement set", set.empty() ? "every set" : set}, {"comparisons", std::to_string(list.comparisons_size())}, {"report written", generated_at}});
  page.Heading("The error, version by version");
  page.Figure(RenderLineChart(chart));
  page.TableOf(t, "Every comparison");
  return page.Html();
}

std::string DiagnosisHtml(const DiagnosisSummary& d, const std::string& generated_at) {
  HtmlPage page(fmt::format("Diagnosis: model '{}' against '{}' ({} scale)", d.model, d.measurements, d.scale));
  page.Provenance({{"model version", d.model},
                   {"measurement set", fmt::format("{} ({} rows)", d.measurements, d.rows)},
                   {"scale", d.scale},
                   {"replicates", fmt::format("{} (paired seeds 1 to {})", d.replicates, d.replicates)},
                   {"kernel version (version+commit)", d.kernel_version},
                   {"report written", generated_at}});
  page.Heading("Verdict");
  page.Paragraph(d.verdict);
  if (!d.next_measurement.empty()) page.Paragraph("Next measurement: " + d.next_measurement);
  BarChart chart;
  chart.id = "fig-candidates";
  chart.value_label = "chi^2/dof after the fit (log)";
  chart.log_y = true;
  chart.y_lines = {d.chi2_per_dof_before, 1.0};
  Table t;
  t.columns = {"rank", "candidate", "strength", "chi2/dof after", "by", "p (LR)", "p (F)", "", "explains"};
  int rank = 0;
  for (const CandidateSummary& c : d.candidates) {
    chart.bars.push_back({c.name, c.chi2_per_dof_after, std::nan(""),
                          fmt::format("{}: {}, chi^2/dof {:.4g}{}", c.name, c.strength, c.chi2_per_dof_after,
                                      c.significant ? ", significant" : "")});
    t.rows.push_back({int64_t(++rank), c.name, c.strength, c.chi2_per_dof_after,
                      std::string(c.verified ? "runs" : "surrogate"), c.p_lr, c.p_f,
                      std::string(c.significant ? "significant" : ""), c.explains.empty() ? "-" : c.explains});
  }
  chart.caption = fmt::format(
      "chi^2/dof after fitting each candidate, best first; the dashed lines are the model as it is "
      "({:.4g}) and 1 (within noise).",
      d.chi2_per_dof_before);
  page.Heading("The candidates");
  page.Figure(RenderBarChart(chart));
  page.TableOf(t, "Every candidate, its best fit and what it explains");
  return page.Html();
}

}  // namespace crosscut::report
