#include "client/loop/diagnosis.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>

#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "client/analysis/regression.h"
#include "client/analysis/statistics.h"

namespace crosscut {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// The re-tuned quantities move at most this many steps: the surrogate is linear in them,
// fitted one step either side.
constexpr double kRetuneReach = 2.0;
// Two fits whose predictions differ by less than chi^2_1's 95 % point over all measured
// rows are not told apart by these measurements.
constexpr double kIndistinguishable = 3.841;

double ToCoordinate(const Candidate& c, double strength) { return KnobCoordinate(c, strength); }
double FromCoordinate(const Candidate& c, double x) { return KnobStrength(c, x); }

// One row's surrogate: f = g(x) + sum_j d_j rho_j, rho_j the j-th knob in steps from its
// value; g quadratic in x for a candidate, a constant for the model as it is.
struct RowSurrogate {
  double a = 0.0, b = 0.0, c = 0.0;
  std::vector<double> d;
  double G(double x) const { return a + b * x + c * x * x; }
};

// Fits every row's surrogate over the points whose strength is present (`candidate`
// true) or absent. The project's least squares (client/analysis) does the fitting.
absl::StatusOr<std::vector<RowSurrogate>> FitSurrogates(const Signature& sig, size_t rows,
                                                        bool candidate) {
  const size_t k = sig.knobs.size();
  std::vector<std::string> symbols = {"X"};
  for (size_t j = 0; j < k; ++j) symbols.push_back(absl::StrFormat("R%d", j));
  std::vector<analysis::Term> terms = {{{}}};
  if (candidate) terms.insert(terms.end(), {{{0}}, {{0, 0}}});
  for (size_t j = 0; j < k; ++j) terms.push_back({{static_cast<int>(j) + 1}});
  std::vector<std::vector<double>> x;
  std::vector<size_t> used;
  for (size_t p = 0; p < sig.points.size(); ++p) {
    const SignaturePoint& pt = sig.points[p];
    if (pt.strength.has_value() != candidate) continue;
    std::vector<double> row = {candidate ? ToCoordinate(sig.candidate, *pt.strength) : 0.0};
    for (size_t j = 0; j < k; ++j)
      row.push_back((pt.retune[j] - sig.knobs[j].value) / sig.knobs[j].step);
    x.push_back(row);
    used.push_back(p);
  }
  std::vector<RowSurrogate> out(rows);
  for (size_t i = 0; i < rows; ++i) {
    std::vector<double> y;
    for (size_t p : used) y.push_back(sig.points[p].mean[i]);
    absl::StatusOr<analysis::Fit> fit = analysis::FitLeastSquares(x, y, terms, symbols);
    if (!fit.ok()) {
      return absl::FailedPreconditionError(absl::StrFormat(
          "%s: row %d: %s", sig.candidate.name, i + 1, fit.status().message()));
    }
    size_t t = 0;
    RowSurrogate& s = out[i];
    s.a = fit->coefficients[t++].value;
    if (candidate) {
      s.b = fit->coefficients[t++].value;
      s.c = fit->coefficients[t++].value;
    }
    for (size_t j = 0; j < k; ++j) s.d.push_back(fit->coefficients[t++].value);
  }
  return out;
}

struct Problem {
  std::vector<double> y, sigma;
  std::vector<bool> counted;  // measured rows
};

// min over rho in [-reach, reach]^k of chi^2 at coordinate x; rho written out.
double ProfileChi2(const Problem& pb, const std::vector<RowSurrogate>& s, double x,
                   std::vector<double>* rho) {
  const size_t k = s.empty() ? 0 : s[0].d.size();
  std::vector<bool> fixed(k, false);
  rho->assign(k, 0.0);
  for (size_t pass = 0; pass <= k; ++pass) {
    std::vector<int> free;
    for (size_t j = 0; j < k; ++j)
      if (!fixed[j]) free.push_back(static_cast<int>(j));
    if (free.empty()) break;
    Eigen::MatrixXd a = Eigen::MatrixXd::Zero(free.size(), free.size());
    Eigen::VectorXd b = Eigen::VectorXd::Zero(free.size());
    for (size_t i = 0; i < s.size(); ++i) {
      if (!pb.counted[i]) continue;
      const double w = 1.0 / (pb.sigma[i] * pb.sigma[i]);
      double r = pb.y[i] - s[i].G(x);
      for (size_t j = 0; j < k; ++j)
        if (fixed[j]) r -= s[i].d[j] * (*rho)[j];
      for (size_t p = 0; p < free.size(); ++p) {
        b(p) += w * s[i].d[free[p]] * r;
        for (size_t q = 0; q < free.size(); ++q) a(p, q) += w * s[i].d[free[p]] * s[i].d[free[q]];
      }
    }
    a.diagonal().array() += 1e-12;  // a knob no row feels stays at its value
    const Eigen::VectorXd sol = a.ldlt().solve(b);
    bool clamped = false;
    for (size_t p = 0; p < free.size(); ++p) {
      (*rho)[free[p]] = sol(p);
      if (std::abs(sol(p)) > kRetuneReach) {
        (*rho)[free[p]] = std::copysign(kRetuneReach, sol(p));
        fixed[free[p]] = clamped = true;
      }
    }
    if (!clamped) break;
  }
  double chi2 = 0.0;
  for (size_t i = 0; i < s.size(); ++i) {
    if (!pb.counted[i]) continue;
    double f = s[i].G(x);
    for (size_t j = 0; j < k; ++j) f += s[i].d[j] * (*rho)[j];
    chi2 += (f - pb.y[i]) * (f - pb.y[i]) / (pb.sigma[i] * pb.sigma[i]);
  }
  return chi2;
}

std::vector<double> Predict(const std::vector<RowSurrogate>& s, double x,
                            const std::vector<double>& rho) {
  std::vector<double> f(s.size());
  for (size_t i = 0; i < s.size(); ++i) {
    f[i] = s[i].G(x);
    for (size_t j = 0; j < rho.size(); ++j) f[i] += s[i].d[j] * rho[j];
  }
  return f;
}

// The best coordinate: a grid over [-1, 1], then golden section around its best node.
double BestCoordinate(const Problem& pb, const std::vector<RowSurrogate>& s) {
  constexpr int kNodes = 200;
  std::vector<double> rho;
  double best_x = -1.0, best = std::numeric_limits<double>::infinity();
  for (int n = 0; n <= kNodes; ++n) {
    const double x = -1.0 + 2.0 * n / kNodes;
    if (const double c = ProfileChi2(pb, s, x, &rho); c < best) best = c, best_x = x;
  }
  double lo = std::max(-1.0, best_x - 2.0 / kNodes), hi = std::min(1.0, best_x + 2.0 / kNodes);
  const double g = 0.5 * (std::sqrt(5.0) - 1.0);
  for (int it = 0; it < 60; ++it) {
    const double m1 = hi - g * (hi - lo), m2 = lo + g * (hi - lo);
    if (ProfileChi2(pb, s, m1, &rho) < ProfileChi2(pb, s, m2, &rho)) {
      hi = m2;
    } else {
      lo = m1;
    }
  }
  // A best at an end of the span is that end, not a digit short of it.
  const double x = 0.5 * (lo + hi);
  return std::abs(std::abs(x) - 1.0) < 1e-6 ? std::copysign(1.0, x) : x;
}

// The strength's SE from the profile's curvature: chi^2 rises by 1 one SE away.
double StrengthSe(const Problem& pb, const std::vector<RowSurrogate>& s, const Candidate& c,
                  double x) {
  const double h = 0.02;
  const double xl = std::max(-1.0, x - h), xr = std::min(1.0, x + h), xm = 0.5 * (xl + xr);
  std::vector<double> rho;
  const double hh = 0.5 * (xr - xl);
  const double curvature = (ProfileChi2(pb, s, xr, &rho) - 2.0 * ProfileChi2(pb, s, xm, &rho) +
                            ProfileChi2(pb, s, xl, &rho)) /
                           (hh * hh);
  if (!(curvature > 0)) return kNaN;
  const double se_x = std::sqrt(2.0 / curvature);
  const double slope = (FromCoordinate(c, xr) - FromCoordinate(c, xl)) / (xr - xl);
  return std::abs(slope) * se_x;
}

std::string Signed(double v) { return absl::StrFormat("%+.1f", v); }

// The rows the fit moves towards their measurement, largest first, and those it leaves
// beyond 2 sigma.
std::string Explains(const std::vector<DiagnosedRow>& rows, const Problem& pb,
                     const std::vector<double>& before, const std::vector<double>& after) {
  struct Move { double gain; std::string text; };
  std::vector<Move> moved, left;
  for (size_t i = 0; i < rows.size(); ++i) {
    if (!pb.counted[i]) continue;
    const double z0 = (before[i] - pb.y[i]) / pb.sigma[i], z1 = (after[i] - pb.y[i]) / pb.sigma[i];
    if (std::abs(z0) > 2.0 && std::abs(z0) - std::abs(z1) > 1.0) {
      moved.push_back({std::abs(z0) - std::abs(z1),
                       absl::StrFormat("%s %s (z %s -> %s)", after[i] > before[i] ? "raises" : "lowers",
                                       rows[i].label, Signed(z0), Signed(z1))});
    } else if (std::abs(z1) > 2.0) {
      left.push_back({std::abs(z1), absl::StrFormat("%s (z %s)", rows[i].label, Signed(z1))});
    }
  }
  auto by_gain = [](const Move& a, const Move& b) { return a.gain > b.gain; };
  std::sort(moved.begin(), moved.end(), by_gain);
  std::sort(left.begin(), left.end(), by_gain);
  std::vector<std::string> parts;
  for (size_t m = 0; m < std::min<size_t>(3, moved.size()); ++m) parts.push_back(moved[m].text);
  if (moved.size() > 3) parts.push_back(absl::StrFormat("%d rows more", moved.size() - 3));
  std::string out = parts.empty() ? "moves no row beyond 2 sigma towards its measurement"
                                  : absl::StrJoin(parts, "; ");
  if (!left.empty()) {
    std::vector<std::string> names;
    for (size_t m = 0; m < std::min<size_t>(2, left.size()); ++m) names.push_back(left[m].text);
    out += "; leaves " + absl::StrJoin(names, ", ") + (left.size() > 2 ? " and more" : "");
  }
  return out;
}

}  // namespace

std::vector<SignaturePoint> SignatureDesign(const Candidate& candidate,
                                            const std::vector<RetuneKnob>& knobs) {
  std::vector<double> at_value;
  for (const RetuneKnob& k : knobs) at_value.push_back(k.value);
  std::vector<SignaturePoint> points;
  auto add = [&](std::optional<double> strength, int knob, double steps) {
    SignaturePoint p{strength, at_value, {}, {}};
    if (knob >= 0) p.retune[knob] += steps * knobs[knob].step;
    points.push_back(std::move(p));
  };
  add(std::nullopt, -1, 0.0);
  for (size_t j = 0; j < knobs.size(); ++j) {
    add(std::nullopt, static_cast<int>(j), -1.0);
    add(std::nullopt, static_cast<int>(j), +1.0);
  }
  const std::vector<double> levels = StrengthLevels(candidate);
  for (double level : levels) add(level, -1, 0.0);
  for (size_t j = 0; j < knobs.size(); ++j) {
    add(levels[1], static_cast<int>(j), -1.0);
    add(levels[1], static_cast<int>(j), +1.0);
  }
  return points;
}

const char* VerdictName(Verdict verdict) {
  switch (verdict) {
    case Verdict::kEffect: return "effect";
    case Verdict::kNoneNeeded: return "none_needed";
    case Verdict::kUnexplained: return "unexplained";
  }
  return "?";
}

namespace {

absl::Status CheckSignature(const Signature& sig, size_t rows) {
  const std::vector<SignaturePoint> design = SignatureDesign(sig.candidate, sig.knobs);
  if (sig.points.size() != design.size()) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "%s: %d signature points, the design has %d", sig.candidate.name, sig.points.size(),
        design.size()));
  }
  for (size_t p = 0; p < design.size(); ++p) {
    const SignaturePoint& pt = sig.points[p];
    if (pt.strength != design[p].strength || pt.retune != design[p].retune ||
        pt.mean.size() != rows || pt.se.size() != rows) {
      return absl::InvalidArgumentError(absl::StrFormat(
          "%s: signature point %d is not the design's, or has not %d rows", sig.candidate.name,
          p + 1, rows));
    }
    for (size_t i = 0; i < rows; ++i) {
      if (!std::isfinite(pt.mean[i])) {
        return absl::FailedPreconditionError(absl::StrFormat(
            "%s: signature point %d gave no value for row %d", sig.candidate.name, p + 1, i + 1));
      }
    }
  }
  return absl::OkStatus();
}

// The rows beyond 2 sigma after the nested re-tune, worst first, in words.
std::string Pattern(const std::vector<DiagnosedRow>& rows, const Problem& pb,
                    const std::vector<double>& nested) {
  std::vector<std::pair<double, std::string>> off;
  for (size_t i = 0; i < rows.size(); ++i) {
    if (!pb.counted[i]) continue;
    const double z = (nested[i] - pb.y[i]) / pb.sigma[i];
    if (std::abs(z) <= 2.0) continue;
    off.emplace_back(std::abs(z), absl::StrFormat("%s too %s (z %s)", rows[i].label,
                                                  z > 0 ? "high" : "low", Signed(z)));
  }
  std::sort(off.begin(), off.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
  std::vector<std::string> parts;
  for (size_t m = 0; m < std::min<size_t>(4, off.size()); ++m) parts.push_back(off[m].second);
  if (parts.empty()) return "no row beyond 2 sigma; the total is";
  return absl::StrJoin(parts, "; ") + (off.size() > 4 ? "; and more" : "");
}

double Separation(const std::vector<double>& a, const std::vector<double>& b, const Problem& pb,
                  bool measured_only) {
  double d2 = 0.0;
  for (size_t i = 0; i < a.size(); ++i) {
    if (measured_only && !pb.counted[i]) continue;
    d2 += (a[i] - b[i]) * (a[i] - b[i]) / (pb.sigma[i] * pb.sigma[i]);
  }
  return d2;
}

// The row where the two fits differ most over its noise: an unmeasured one when any
// separates them by 2 sigma, else a measured one (to repeat more often).
std::string NextMeasurement(const std::vector<DiagnosedRow>& rows, const Problem& pb,
                            const CandidateFit& a, const CandidateFit& b) {
  int best[2] = {-1, -1};
  double gap[2] = {0.0, 0.0};
  for (size_t i = 0; i < rows.size(); ++i) {
    const int kind = pb.counted[i] ? 1 : 0;
    const double g = std::abs(a.predicted[i] - b.predicted[i]) / pb.sigma[i];
    if (g > gap[kind]) gap[kind] = g, best[kind] = static_cast<int>(i);
  }
  const int kind = gap[0] >= 2.0 || best[1] < 0 ? 0 : 1;
  if (best[kind] < 0) return "";
  if (std::max(gap[0], gap[1]) < 1.0) {
    return absl::StrFormat(
        "no observable of these conditions tells %s from %s by a sigma: they need a test "
        "condition where their laws differ",
        a.name, b.name);
  }
  return absl::StrFormat("%s: %s predicts %.4g, %s %.4g (%.1f sigma apart)%s",
                         rows[best[kind]].label, a.name, a.predicted[best[kind]], b.name,
                         b.predicted[best[kind]], gap[kind],
                         kind == 1 ? "; measured already: repeat it more often" : "");
}

// A fit's tests against the nested model (its chi^2 and dof set).
void Tests(const Diagnosis& d, CandidateFit& fit) {
  fit.chi2_drop = std::max(0.0, d.chi2_nested - fit.chi2);
  fit.lr_p = analysis::ChiSquaredUpperP(fit.chi2_drop, 1.0);
  fit.f_p = fit.dof > 0 && fit.chi2 > 0
                ? analysis::FisherUpperP(fit.chi2_drop / (fit.chi2 / fit.dof), 1.0, fit.dof)
                : (fit.chi2_drop > 0 ? 0.0 : 1.0);
  fit.fit_p = fit.dof > 0 ? analysis::ChiSquaredUpperP(fit.chi2, fit.dof) : 1.0;
  fit.significant = fit.lr_p < d.alpha && fit.f_p < 0.05;
}

// The verdict, the confusions and the next measurement, from the ranked fits.
void Decide(Diagnosis& d, const std::vector<DiagnosedRow>& rows, const Problem& pb,
            const std::vector<double>& nested_prediction, const DiagnosisOptions& options) {
  for (CandidateFit& a : d.candidates) {
    if (!a.significant) continue;
    for (const CandidateFit& b : d.candidates) {
      if (&a == &b || !b.significant) continue;
      if (Separation(a.predicted, b.predicted, pb, true) < kIndistinguishable)
        a.confused_with.push_back(b.name);
    }
  }
  // Only candidates the data cannot tell apart call for a measurement to separate them.
  const CandidateFit& first = d.candidates.front();
  d.next_measurement.clear();
  for (const CandidateFit& c : d.candidates) {
    if (!first.confused_with.empty() && c.name == first.confused_with.front())
      d.next_measurement = NextMeasurement(rows, pb, first, c);
  }
  const double before_p = analysis::ChiSquaredUpperP(d.chi2_before, d.dof_before);
  const double nested_p =
      d.dof_nested > 0 ? analysis::ChiSquaredUpperP(d.chi2_nested, d.dof_nested) : before_p;
  if (before_p >= options.noise_level || nested_p >= options.noise_level) {
    d.verdict = Verdict::kNoneNeeded;
    return;
  }
  const CandidateFit& best = d.candidates.front();
  if (best.significant && best.fit_p >= options.explained_level) {
    d.verdict = Verdict::kEffect;
    return;
  }
  d.verdict = Verdict::kUnexplained;
  d.pattern = Pattern(rows, pb, nested_prediction);
}

}  // namespace

absl::StatusOr<Diagnosis> Diagnose(const std::vector<DiagnosedRow>& rows,
                                   const std::vector<Signature>& signatures,
                                   const DiagnosisOptions& options) {
  if (signatures.empty()) return absl::InvalidArgumentError("diagnose: no candidate to weigh");
  for (const Signature& sig : signatures)
    if (absl::Status s = CheckSignature(sig, rows.size()); !s.ok()) return s;
  // The uncertainty of each row: the measurement's and the model's replicate SE there.
  Problem pb;
  const SignaturePoint& as_is = signatures[0].points[0];
  for (size_t i = 0; i < rows.size(); ++i) {
    pb.y.push_back(rows[i].measured);
    const double se = std::isfinite(as_is.se[i]) ? as_is.se[i] : 0.0;
    pb.sigma.push_back(std::sqrt(rows[i].u * rows[i].u + se * se));
    pb.counted.push_back(rows[i].is_measured);
  }
  Diagnosis d;
  d.rows = std::count(pb.counted.begin(), pb.counted.end(), true);
  const int64_t k = static_cast<int64_t>(signatures[0].knobs.size());
  for (size_t i = 0; i < rows.size(); ++i)
    if (pb.counted[i])
      d.chi2_before += std::pow((as_is.mean[i] - pb.y[i]) / pb.sigma[i], 2);
  d.dof_before = d.rows;
  absl::StatusOr<std::vector<RowSurrogate>> nested = FitSurrogates(signatures[0], rows.size(), false);
  if (!nested.ok()) return nested.status();
  std::vector<double> nested_rho;
  d.chi2_nested = ProfileChi2(pb, *nested, 0.0, &nested_rho);
  d.dof_nested = d.rows - k;
  for (int64_t j = 0; j < k; ++j)
    d.nested_retune.push_back(signatures[0].knobs[j].value +
                              nested_rho[j] * signatures[0].knobs[j].step);
  const std::vector<double> nested_prediction = Predict(*nested, 0.0, nested_rho);
  d.alpha = options.family_alpha / static_cast<double>(signatures.size());
  for (const Signature& sig : signatures) {
    absl::StatusOr<std::vector<RowSurrogate>> s = FitSurrogates(sig, rows.size(), true);
    if (!s.ok()) return s.status();
    CandidateFit fit;
    fit.name = sig.candidate.name;
    const double x = BestCoordinate(pb, *s);
    std::vector<double> rho;
    fit.chi2 = ProfileChi2(pb, *s, x, &rho);
    fit.strength = FromCoordinate(sig.candidate, x);
    fit.strength_se = StrengthSe(pb, *s, sig.candidate, x);
    for (size_t j = 0; j < rho.size(); ++j)
      fit.retune.push_back(sig.knobs[j].value + rho[j] * sig.knobs[j].step);
    fit.dof = d.rows - k - 1;
    Tests(d, fit);
    fit.predicted = Predict(*s, x, rho);
    fit.explains = Explains(rows, pb, as_is.mean, fit.predicted);
    d.candidates.push_back(std::move(fit));
  }
  std::stable_sort(d.candidates.begin(), d.candidates.end(),
                   [](const CandidateFit& a, const CandidateFit& b) { return a.chi2 < b.chi2; });
  d.sigma = pb.sigma;
  d.as_is_prediction = as_is.mean;
  d.nested_prediction = nested_prediction;
  Decide(d, rows, pb, nested_prediction, options);
  return d;
}

absl::Status Reassess(Diagnosis& d, const std::vector<DiagnosedRow>& rows,
                      const std::map<std::string, std::vector<double>>& simulated,
                      const DiagnosisOptions& options) {
  Problem pb;
  for (size_t i = 0; i < rows.size(); ++i) {
    pb.y.push_back(rows[i].measured);
    pb.counted.push_back(rows[i].is_measured);
  }
  pb.sigma = d.sigma;
  for (CandidateFit& fit : d.candidates) {
    const auto it = simulated.find(fit.name);
    if (it == simulated.end()) continue;
    if (it->second.size() != rows.size()) {
      return absl::InvalidArgumentError(absl::StrFormat(
          "%s: %d simulated values for %d rows", fit.name, it->second.size(), rows.size()));
    }
    double chi2 = 0.0;
    for (size_t i = 0; i < rows.size(); ++i) {
      if (!pb.counted[i]) continue;
      if (!std::isfinite(it->second[i])) {
        return absl::FailedPreconditionError(absl::StrFormat(
            "%s: the runs at its best fit gave no value for %s", fit.name, rows[i].label));
      }
      chi2 += std::pow((it->second[i] - pb.y[i]) / pb.sigma[i], 2);
    }
    // Unmeasured rows keep the surrogate's prediction where the runs gave none.
    for (size_t i = 0; i < rows.size(); ++i)
      if (std::isfinite(it->second[i])) fit.predicted[i] = it->second[i];
    fit.chi2 = chi2;
    fit.verified = true;
    Tests(d, fit);
    fit.explains = Explains(rows, pb, d.as_is_prediction, fit.predicted);
    fit.confused_with.clear();
  }
  std::stable_sort(d.candidates.begin(), d.candidates.end(),
                   [](const CandidateFit& a, const CandidateFit& b) { return a.chi2 < b.chi2; });
  d.pattern.clear();
  Decide(d, rows, pb, d.nested_prediction, options);
  return absl::OkStatus();
}

}  // namespace crosscut
