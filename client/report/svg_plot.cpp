#include "client/report/svg_plot.h"

#include <algorithm>
#include <limits>

#include "fmt/format.h"

namespace crosscut::report {
namespace {

// The plot area inside the SVG, px.
constexpr double kWidth = 800, kHeight = 400;
constexpr double kLeft = 78, kRight = 260, kTop = 18, kBottom = 52;

struct Range {
  double lo = std::numeric_limits<double>::infinity();
  double hi = -std::numeric_limits<double>::infinity();
  void Add(double v) {
    if (!std::isfinite(v)) return;
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  // Never empty or degenerate: a single value gets a margin of its own size (or 1).
  Range Padded() const {
    Range r = *this;
    if (!std::isfinite(r.lo)) return {0.0, 1.0};
    if (r.hi - r.lo <= 0.0) {
      const double margin = r.lo != 0.0 ? 0.1 * std::abs(r.lo) : 1.0;
      r.lo -= margin;
      r.hi += margin;
    }
    return r;
  }
};

// Maps data to pixels; a log axis maps log10 of the value (its range is kept in log10).
struct Frame {
  Range x, y;
  bool log_y = false;
  double X(double v) const { return kLeft + (v - x.lo) / (x.hi - x.lo) * (kWidth - kLeft - kRight); }
  double Y(double v) const {
    const double t = log_y ? std::log10(v) : v;
    return kHeight - kBottom - (t - y.lo) / (y.hi - y.lo) * (kHeight - kTop - kBottom);
  }
  bool Drawable(double v) const { return std::isfinite(v) && (!log_y || v > 0.0); }
};

std::string Number(double v) {
  if (v == 0.0) return "0";
  return fmt::format("{:.4g}", v);
}

// One marker shape per series, so that the series read apart without colour too.
std::string Marker(size_t series, double x, double y, const char* colour) {
  switch (series % 4) {
    case 0:
      return fmt::format(R"svg(<circle class="point" cx="{:.1f}" cy="{:.1f}" r="4" fill="{}"/>)svg", x, y, colour);
    case 1:
      return fmt::format(R"svg(<rect class="point" x="{:.1f}" y="{:.1f}" width="8" height="8" fill="{}"/>)svg",
                         x - 4, y - 4, colour);
    case 2:
      return fmt::format(R"svg(<path class="point" d="M{:.1f},{:.1f} l5,8 h-10 z" fill="{}"/>)svg", x,
                         y - 5, colour);
    default:
      return fmt::format(R"svg(<path class="point" d="M{:.1f},{:.1f} l5,5 l-5,5 l-5,-5 z" fill="{}"/>)svg",
                         x, y - 5, colour);
  }
}

Frame FrameOf(const LineChart& chart) {
  Range x, y;
  auto add_y = [&](double v) {
    if (!chart.log_y) y.Add(v);
    else if (v > 0.0) y.Add(std::log10(v));
  };
  for (const PlotSeries& s : chart.series) {
    for (const PlotPoint& p : s.points) {
      x.Add(p.x);
      add_y(p.y);
      if (std::isfinite(p.error)) {
        add_y(p.y - p.error);
        add_y(p.y + p.error);
      }
    }
  }
  for (double v : chart.y_lines) add_y(v);
  for (const YBand& b : chart.y_bands) {
    add_y(b.lo);
    add_y(b.hi);
  }
  Frame f{x.Padded(), y.Padded(), chart.log_y};
  // A little room beside the outermost points and above and below the data.
  const double dx = 0.05 * (f.x.hi - f.x.lo), dy = 0.06 * (f.y.hi - f.y.lo);
  f.x = {f.x.lo - dx, f.x.hi + dx};
  f.y = {f.y.lo - dy, f.y.hi + dy};
  return f;
}

// The y ticks: round numbers, or the powers of ten a log axis spans.
std::vector<double> YTicks(const Frame& f) {
  if (!f.log_y) return NiceTicks(f.y.lo, f.y.hi);
  std::vector<double> ticks;
  for (double k = std::ceil(f.y.lo); k <= std::floor(f.y.hi); k += 1.0) ticks.push_back(std::pow(10.0, k));
  return ticks;
}

// Category labels too long to stand side by side are slanted, in extra room below.
bool CategoriesSlanted(const LineChart& chart) {
  if (chart.x_categories.empty()) return false;
  const double room = (kWidth - kLeft - kRight) / double(chart.x_categories.size());
  for (const std::string& c : chart.x_categories)
    if (6.5 * double(c.size()) > room) return true;
  return false;
}

double ExtraHeight(const LineChart& chart) { return CategoriesSlanted(chart) ? 150.0 : 0.0; }

std::string Axes(const LineChart& chart, const Frame& f) {
  std::string out;
  const double x0 = kLeft, x1 = kWidth - kRight, y0 = kHeight - kBottom, y1 = kTop;
  out += fmt::format(R"svg(<rect class="plot-area" x="{}" y="{}" width="{}" height="{}" fill="none" stroke="#444"/>)svg",
                     x0, y1, x1 - x0, y0 - y1);
  for (double t : YTicks(f)) {
    const double y = f.Y(t);
    out += fmt::format(R"svg(<line x1="{}" x2="{}" y1="{:.1f}" y2="{:.1f}" stroke="#ddd"/>)svg", x0, x1, y, y);
    out += fmt::format(R"svg(<text x="{}" y="{:.1f}" text-anchor="end" class="tick">{}</text>)svg", x0 - 6, y + 4, Number(t));
  }
  if (!chart.x_categories.empty()) {
    const bool slanted = CategoriesSlanted(chart);
    for (size_t i = 0; i < chart.x_categories.size(); ++i) {
      std::string label = chart.x_categories[i];
      if (label.size() > 44) label = label.substr(0, 42) + "..";
      out += slanted ? fmt::format(R"svg(<text transform="translate({:.1f},{}) rotate(-35)" text-anchor="end" class="tick">{}</text>)svg",
                                   f.X(double(i)) + 4, y0 + 14, EscapeXml(label))
                     : fmt::format(R"svg(<text x="{:.1f}" y="{}" text-anchor="middle" class="tick">{}</text>)svg",
                                   f.X(double(i)), y0 + 18, EscapeXml(label));
    }
  } else {
    for (double t : NiceTicks(f.x.lo, f.x.hi)) {
      const double x = f.X(t);
      out += fmt::format(R"svg(<line x1="{:.1f}" x2="{:.1f}" y1="{}" y2="{}" stroke="#444"/>)svg", x, x, y0, y0 + 5);
      out += fmt::format(R"svg(<text x="{:.1f}" y="{}" text-anchor="middle" class="tick">{}</text>)svg", x, y0 + 18, Number(t));
    }
  }
  out += fmt::format(R"svg(<text x="{:.1f}" y="{}" text-anchor="middle" class="axis-label">{}</text>)svg", 0.5 * (x0 + x1),
                     kHeight - 12 + ExtraHeight(chart), EscapeXml(chart.x_label));
  out += fmt::format(R"svg(<text transform="translate(18,{:.1f}) rotate(-90)" text-anchor="middle" class="axis-label">{}</text>)svg",
                     0.5 * (y0 + y1), EscapeXml(chart.y_label));
  return out;
}

std::string Bands(const LineChart& chart, const Frame& f) {
  std::string out;
  const double top = kTop, bottom = kHeight - kBottom;
  for (const XBand& b : chart.bands) {
    const double lo = std::max(f.X(std::max(b.lo, f.x.lo)), kLeft);
    const double hi = std::min(f.X(std::min(b.hi, f.x.hi)), kWidth - kRight);
    if (hi <= lo) continue;
    out += fmt::format(R"svg(<g class="band"><title>{}</title><rect x="{:.1f}" y="{}" width="{:.1f}" height="{}" fill="#009E73" fill-opacity="0.10"/>)svg",
                       EscapeXml(b.label), lo, top, hi - lo, bottom - top);
    // Written inside the band, from the edge that lies within the plot.
    const bool from_right = hi >= kWidth - kRight - 0.5 && lo > kLeft + 0.5;
    out += fmt::format(R"svg(<text x="{:.1f}" y="{}" text-anchor="{}" class="band-label">{}</text></g>)svg",
                       from_right ? hi - 4 : lo + 4, top + 14, from_right ? "end" : "start",
                       EscapeXml(b.label));
  }
  for (const YBand& b : chart.y_bands) {
    const double y_hi = std::max(f.Y(b.hi), kTop), y_lo = std::min(f.Y(b.lo), bottom);
    if (y_lo <= y_hi) continue;
    out += fmt::format(R"svg(<g class="band"><title>{}</title><rect x="{}" y="{:.1f}" width="{}" height="{:.1f}" fill="#56B4E9" fill-opacity="0.12"/></g>)svg",
                       EscapeXml(b.label), kLeft, y_hi, kWidth - kLeft - kRight, y_lo - y_hi);
  }
  for (double v : chart.y_lines) {
    if (!f.Drawable(v)) continue;
    const double y = f.Y(v);
    out += fmt::format(R"svg(<line class="reference" x1="{}" x2="{}" y1="{:.1f}" y2="{:.1f}" stroke="#666" stroke-dasharray="5,4"/>)svg",
                       kLeft, kWidth - kRight, y, y);
  }
  return out;
}

std::string Series(const PlotSeries& s, size_t index, const Frame& f, bool lines) {
  const char* colour = SeriesColour(index);
  std::string line, marks;
  for (const PlotPoint& p : s.points) {
    if (!f.Drawable(p.y)) continue;
    const double x = f.X(p.x), y = f.Y(p.y);
    line += fmt::format("{}{:.1f},{:.1f}", line.empty() ? "" : " ", x, y);
    if (std::isfinite(p.error) && p.error > 0.0) {
      const double ylo = f.Drawable(p.y - p.error) ? f.Y(p.y - p.error) : kHeight - kBottom;
      const double yhi = f.Y(p.y + p.error);
      marks += fmt::format(R"svg(<path class="error-bar" d="M{0:.1f},{1:.1f} V{2:.1f} M{3:.1f},{1:.1f} h8 M{3:.1f},{2:.1f} h8" stroke="{4}" fill="none"/>)svg",
                           x, ylo, yhi, x - 4, colour);
    }
    std::string tip = p.tip.empty() ? fmt::format("{}: {}", s.name, Number(p.y)) : p.tip;
    if (!p.flag.empty()) {
      tip += " (" + p.flag + ")";
      marks += fmt::format(R"svg(<circle class="flagged" cx="{:.1f}" cy="{:.1f}" r="8" fill="none" stroke="#D55E00" stroke-width="2"/>)svg",
                           x, y);
    }
    marks += "<g><title>" + EscapeXml(tip) + "</title>" + Marker(index, x, y, colour) + "</g>";
  }
  size_t drawn = 0;
  for (const PlotPoint& p : s.points) drawn += f.Drawable(p.y) ? 1 : 0;
  const std::string polyline =
      lines ? fmt::format(R"svg(<polyline points="{}" fill="none" stroke="{}" stroke-width="1.8"/>)svg", line, colour)
            : "";
  return fmt::format(R"svg(<g class="series" data-series="{}" data-points="{}">{}{}</g>)svg",
                     EscapeXml(s.name), drawn, polyline, marks);
}

std::string Legend(const std::vector<PlotSeries>& series, bool flagged, const std::string& flag_legend) {
  std::string out;
  double y = kTop + 10;
  const double x = kWidth - kRight + 16;
  for (size_t i = 0; i < series.size(); ++i, y += 20) {
    out += fmt::format(R"svg(<line x1="{}" x2="{}" y1="{}" y2="{}" stroke="{}" stroke-width="1.8"/>)svg", x, x + 24, y, y,
                       SeriesColour(i));
    out += Marker(i, x + 12, y, SeriesColour(i));
    out += fmt::format(R"svg(<text x="{}" y="{}" class="legend">{}</text>)svg", x + 32, y + 4, EscapeXml(series[i].name));
  }
  if (flagged) {
    out += fmt::format(R"svg(<circle cx="{}" cy="{}" r="7" fill="none" stroke="#D55E00" stroke-width="2"/>)svg", x + 12, y);
    out += fmt::format(R"svg(<text x="{}" y="{}" class="legend">{}</text>)svg", x + 32, y + 4, EscapeXml(flag_legend));
  }
  return "<g class=\"legend\">" + out + "</g>";
}

std::string Figure(const std::string& id, const std::string& svg, const std::string& caption,
                   double extra_height = 0.0) {
  const double height = kHeight + extra_height;
  return fmt::format(
      R"svg(<figure id="{}"><svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 {} {}" width="{}" height="{}" role="img">{}</svg><figcaption>{}</figcaption></figure>)svg",
      EscapeXml(id), kWidth, height, kWidth, height, svg, EscapeXml(caption));
}

}  // namespace

std::string EscapeXml(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (const char c : text) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&#39;"; break;
      default: out += c;
    }
  }
  return out;
}

std::vector<double> NiceTicks(double lo, double hi, int target) {
  if (!(hi > lo) || !std::isfinite(lo) || !std::isfinite(hi)) return {};
  const double raw = (hi - lo) / std::max(1, target);
  const double magnitude = std::pow(10.0, std::floor(std::log10(raw)));
  double step = magnitude;
  for (double m : {1.0, 2.0, 5.0, 10.0}) {
    step = m * magnitude;
    if (step >= raw) break;
  }
  // k x step, not a running sum, so that no tick drifts off its round value.
  std::vector<double> ticks;
  const double first = std::ceil(lo / step - 1e-9), last = std::floor(hi / step + 1e-9);
  for (double k = first; k <= last; k += 1.0) ticks.push_back(k == 0.0 ? 0.0 : k * step);
  return ticks;
}

const char* SeriesColour(size_t i) {
  // Okabe & Ito (2008), without the yellow, too light on white.
  static const char* const kPalette[] = {"#0072B2", "#E69F00", "#009E73", "#CC79A7",
                                         "#56B4E9", "#D55E00", "#000000"};
  return kPalette[i % (sizeof(kPalette) / sizeof(kPalette[0]))];
}

std::string RenderLineChart(const LineChart& chart) {
  const Frame f = FrameOf(chart);
  bool flagged = false;
  std::string series;
  for (size_t i = 0; i < chart.series.size(); ++i) {
    series += Series(chart.series[i], i, f, chart.lines);
    for (const PlotPoint& p : chart.series[i].points) flagged = flagged || !p.flag.empty();
  }
  return Figure(chart.id,
                Bands(chart, f) + Axes(chart, f) + series + Legend(chart.series, flagged, chart.flag_legend),
                chart.caption, ExtraHeight(chart));
}

std::string RenderBarChart(const BarChart& chart) {
  LineChart frame_only;  // the bars share the line chart's axes and reference lines
  frame_only.y_label = chart.value_label;
  frame_only.log_y = chart.log_y;
  frame_only.y_lines = chart.y_lines;
  PlotSeries all{"bars", {}};
  for (size_t i = 0; i < chart.bars.size(); ++i) {
    all.points.push_back({double(i), chart.bars[i].value, chart.bars[i].error});
    frame_only.x_categories.push_back(chart.bars[i].label);
  }
  if (!chart.log_y) all.points.push_back({0.0, 0.0});  // linear bars stand on zero
  frame_only.series = {all};
  Frame f = FrameOf(frame_only);
  f.x = {-0.7, double(chart.bars.size()) - 0.3};
  const double floor = chart.log_y ? kHeight - kBottom : f.Y(0.0);
  std::string bars;
  const double width = 0.6 * (f.X(1.0) - f.X(0.0));
  for (size_t i = 0; i < chart.bars.size(); ++i) {
    const Bar& b = chart.bars[i];
    if (!f.Drawable(b.value)) continue;
    const double x = f.X(double(i)), top = std::min(f.Y(b.value), floor), bottom = std::max(f.Y(b.value), floor);
    bars += fmt::format(R"svg(<g class="bar"><title>{}</title><rect class="point" x="{:.1f}" y="{:.1f}" width="{:.1f}" height="{:.1f}" fill="{}"/></g>)svg",
                        EscapeXml(b.tip.empty() ? b.label + ": " + Number(b.value) : b.tip), x - 0.5 * width, top,
                        width, std::max(0.5, bottom - top), SeriesColour(0));
  }
  const std::string group = fmt::format(R"svg(<g class="series" data-series="{}" data-points="{}">{}</g>)svg",
                                        EscapeXml(chart.value_label), chart.bars.size(), bars);
  frame_only.series.clear();
  return Figure(chart.id, Bands(frame_only, f) + Axes(frame_only, f) + group, chart.caption,
                ExtraHeight(frame_only));
}

}  // namespace crosscut::report
