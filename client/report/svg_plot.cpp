#include "client/report/svg_plot.h"

#include <algorithm>
#include <limits>

#include "fmt/format.h"

namespace crosscut::report {
namespace {

// The plot area inside the SVG, px.
constexpr double kWidth = 720, kHeight = 400;
constexpr double kLeft = 78, kRight = 180, kTop = 18, kBottom = 52;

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

// Maps data to pixels.
struct Frame {
  Range x, y;
  double X(double v) const { return kLeft + (v - x.lo) / (x.hi - x.lo) * (kWidth - kLeft - kRight); }
  double Y(double v) const { return kHeight - kBottom - (v - y.lo) / (y.hi - y.lo) * (kHeight - kTop - kBottom); }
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
  for (const PlotSeries& s : chart.series) {
    for (const PlotPoint& p : s.points) {
      x.Add(p.x);
      y.Add(p.y);
      if (std::isfinite(p.error)) {
        y.Add(p.y - p.error);
        y.Add(p.y + p.error);
      }
    }
  }
  for (double v : chart.y_lines) y.Add(v);
  Frame f{x.Padded(), y.Padded()};
  // A little room beside the outermost points and above and below the data.
  const double dx = 0.05 * (f.x.hi - f.x.lo), dy = 0.06 * (f.y.hi - f.y.lo);
  f.x = {f.x.lo - dx, f.x.hi + dx};
  f.y = {f.y.lo - dy, f.y.hi + dy};
  return f;
}

std::string Axes(const LineChart& chart, const Frame& f) {
  std::string out;
  const double x0 = kLeft, x1 = kWidth - kRight, y0 = kHeight - kBottom, y1 = kTop;
  out += fmt::format(R"svg(<rect class="plot-area" x="{}" y="{}" width="{}" height="{}" fill="none" stroke="#444"/>)svg",
                     x0, y1, x1 - x0, y0 - y1);
  for (double t : NiceTicks(f.y.lo, f.y.hi)) {
    const double y = f.Y(t);
    out += fmt::format(R"svg(<line x1="{}" x2="{}" y1="{:.1f}" y2="{:.1f}" stroke="#ddd"/>)svg", x0, x1, y, y);
    out += fmt::format(R"svg(<text x="{}" y="{:.1f}" text-anchor="end" class="tick">{}</text>)svg", x0 - 6, y + 4, Number(t));
  }
  if (!chart.x_categories.empty()) {
    for (size_t i = 0; i < chart.x_categories.size(); ++i) {
      out += fmt::format(R"svg(<text x="{:.1f}" y="{}" text-anchor="middle" class="tick">{}</text>)svg", f.X(double(i)),
                         y0 + 18, EscapeXml(chart.x_categories[i]));
    }
  } else {
    for (double t : NiceTicks(f.x.lo, f.x.hi)) {
      const double x = f.X(t);
      out += fmt::format(R"svg(<line x1="{:.1f}" x2="{:.1f}" y1="{}" y2="{}" stroke="#444"/>)svg", x, x, y0, y0 + 5);
      out += fmt::format(R"svg(<text x="{:.1f}" y="{}" text-anchor="middle" class="tick">{}</text>)svg", x, y0 + 18, Number(t));
    }
  }
  out += fmt::format(R"svg(<text x="{:.1f}" y="{}" text-anchor="middle" class="axis-label">{}</text>)svg", 0.5 * (x0 + x1),
                     kHeight - 12, EscapeXml(chart.x_label));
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
  for (double v : chart.y_lines) {
    const double y = f.Y(v);
    out += fmt::format(R"svg(<line class="reference" x1="{}" x2="{}" y1="{:.1f}" y2="{:.1f}" stroke="#666" stroke-dasharray="5,4"/>)svg",
                       kLeft, kWidth - kRight, y, y);
  }
  return out;
}

std::string Series(const PlotSeries& s, size_t index, const Frame& f) {
  const char* colour = SeriesColour(index);
  std::string line, marks;
  for (const PlotPoint& p : s.points) {
    if (!std::isfinite(p.y)) continue;
    const double x = f.X(p.x), y = f.Y(p.y);
    line += fmt::format("{}{:.1f},{:.1f}", line.empty() ? "" : " ", x, y);
    if (std::isfinite(p.error) && p.error > 0.0) {
      const double ylo = f.Y(p.y - p.error), yhi = f.Y(p.y + p.error);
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
  for (const PlotPoint& p : s.points) drawn += std::isfinite(p.y) ? 1 : 0;
  return fmt::format(R"svg(<g class="series" data-series="{}" data-points="{}"><polyline points="{}" fill="none" stroke="{}" stroke-width="1.8"/>{}</g>)svg",
                     EscapeXml(s.name), drawn, line, colour, marks);
}

std::string Legend(const std::vector<PlotSeries>& series, bool flagged) {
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
    out += fmt::format(R"svg(<text x="{}" y="{}" class="legend">flagged run</text>)svg", x + 32, y + 4);
  }
  return "<g class=\"legend\">" + out + "</g>";
}

std::string Figure(const std::string& id, const std::string& svg, const std::string& caption) {
  return fmt::format(
      R"svg(<figure id="{}"><svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 {} {}" width="{}" height="{}" role="img">{}</svg><figcaption>{}</figcaption></figure>)svg",
      EscapeXml(id), kWidth, kHeight, kWidth, kHeight, svg, EscapeXml(caption));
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
    series += Series(chart.series[i], i, f);
    for (const PlotPoint& p : chart.series[i].points) flagged = flagged || !p.flag.empty();
  }
  return Figure(chart.id, Bands(chart, f) + Axes(chart, f) + series + Legend(chart.series, flagged),
                chart.caption);
}

std::string RenderBarChart(const BarChart& chart) {
  LineChart frame_only;  // the bars share the line chart's axes
  frame_only.x_label = "";
  frame_only.y_label = chart.value_label;
  PlotSeries all{"bars", {}};
  for (size_t i = 0; i < chart.bars.size(); ++i) {
    all.points.push_back({double(i), chart.bars[i].value, chart.bars[i].error});
    frame_only.x_categories.push_back(chart.bars[i].label);
  }
  all.points.push_back({0.0, 0.0});  // the bars stand on zero
  frame_only.series = {all};
  Frame f = FrameOf(frame_only);
  f.x = {-0.7, double(chart.bars.size()) - 0.3};
  std::string bars;
  const double width = 0.6 * (f.X(1.0) - f.X(0.0));
  for (size_t i = 0; i < chart.bars.size(); ++i) {
    const Bar& b = chart.bars[i];
    const double x = f.X(double(i)), y = f.Y(std::max(0.0, b.value)), y0 = f.Y(std::min(0.0, b.value));
    bars += fmt::format(R"svg(<g class="bar"><title>{}</title><rect class="point" x="{:.1f}" y="{:.1f}" width="{:.1f}" height="{:.1f}" fill="{}"/></g>)svg",
                        EscapeXml(b.tip.empty() ? b.label + ": " + Number(b.value) : b.tip), x - 0.5 * width, y,
                        width, std::max(0.5, y0 - y), SeriesColour(0));
  }
  const std::string group = fmt::format(R"svg(<g class="series" data-series="{}" data-points="{}">{}</g>)svg",
                                        EscapeXml(chart.value_label), chart.bars.size(), bars);
  frame_only.series.clear();
  return Figure(chart.id, Axes(frame_only, f) + group, chart.caption);
}

}  // namespace crosscut::report
