#pragma once
// A small SVG chart writer for the HTML reports: line charts with error bars, shaded
// rule regions, reference lines and flagged points, and bar charts. Inline SVG only (a
// report fetches nothing when it is viewed), a colour-blind-safe palette (Okabe & Ito)
// with a marker shape per series, axes with units. Each chart is a <figure> whose id names
// it and whose series carry data-series / data-points, which the browser test counts.
#include <cmath>
#include <string>
#include <string_view>
#include <vector>

namespace crosscut::report {

struct PlotPoint {
  double x = 0.0, y = 0.0;
  double error = std::nan("");  // half-width of the error bar (NaN: none)
  std::string flag;             // non-empty: drawn ringed, with this as its tooltip
  std::string tip;              // tooltip of the point
};

struct PlotSeries {
  std::string name;
  std::vector<PlotPoint> points;
};

// A shaded stretch of the x axis, e.g. where one of Gy's rules holds.
struct XBand {
  double lo = -INFINITY, hi = INFINITY;
  std::string label;
};

// A shaded stretch of the y axis, e.g. |z| <= 2.
struct YBand {
  double lo = -INFINITY, hi = INFINITY;
  std::string label;
};

struct LineChart {
  std::string id;       // the figure's element id, e.g. fig-extraction-aperture_mm
  std::string caption;  // under the chart
  std::string x_label, y_label;  // with their units, e.g. "aperture (mm)"
  std::vector<PlotSeries> series;
  std::vector<XBand> bands;
  std::vector<double> y_lines;  // horizontal reference lines, e.g. 100 % extraction
  std::vector<YBand> y_bands;
  bool log_y = false;           // a logarithmic y axis (values <= 0 are not drawn)
  bool lines = true;            // join each series' points (false: a dot plot)
  std::string flag_legend = "flagged run";  // what a ringed point means
  // Category names of the x positions 0, 1, ... when the levels are not numbers.
  std::vector<std::string> x_categories;
};

struct Bar {
  std::string label;
  double value = 0.0;
  double error = std::nan("");
  std::string tip;
};

struct BarChart {
  std::string id, caption, value_label;
  std::vector<Bar> bars;
  bool log_y = false;           // bars stand on the axis' floor
  std::vector<double> y_lines;  // e.g. the value before, to read each bar against
};

std::string EscapeXml(std::string_view text);

// About `target` round-numbered ticks covering [lo, hi] (steps of 1, 2 or 5 x 10^k).
std::vector<double> NiceTicks(double lo, double hi, int target = 6);

// The i-th colour of the palette (cycling).
const char* SeriesColour(size_t i);

// The chart as a <figure id=...> holding an <svg>.
std::string RenderLineChart(const LineChart& chart);
std::string RenderBarChart(const BarChart& chart);

}  // namespace crosscut::report
