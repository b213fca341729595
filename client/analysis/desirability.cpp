#include "client/analysis/desirability.h"

#include <algorithm>
#include <cmath>

#include "absl/strings/str_format.h"

namespace crosscut::analysis {

absl::Status ValidateGoal(const Goal& g) {
  if (!(g.low < g.target && g.target < g.high)) {
    return absl::InvalidArgumentError(
        absl::StrFormat("goal %s: low=%g, target=%g, high=%g must satisfy low < target < high",
                        g.response, g.low, g.target, g.high));
  }
  for (const auto& [name, v] :
       {std::pair{"shape_below", g.shape_below}, std::pair{"shape_above", g.shape_above},
        std::pair{"importance", g.importance}}) {
    if (!(v >= 0.1 && v <= 10)) {
      return absl::InvalidArgumentError(
          absl::StrFormat("goal %s: %s=%g must be in [0.1, 10]", g.response, name, v));
    }
  }
  return absl::OkStatus();
}

double Desirability(const Goal& g, double y) {
  if (!(y >= g.low && y <= g.high)) return 0.0;
  if (y <= g.target) return std::pow((y - g.low) / (g.target - g.low), g.shape_below);
  return std::pow((g.high - y) / (g.high - g.target), g.shape_above);
}

double CompositeDesirability(const std::vector<Goal>& goals, const std::vector<double>& responses) {
  double log_sum = 0.0, weight = 0.0;
  for (size_t k = 0; k < goals.size(); ++k) {
    const double d = Desirability(goals[k], responses[k]);
    if (d <= 0.0) return 0.0;
    log_sum += goals[k].importance * std::log(d);
    weight += goals[k].importance;
  }
  return weight > 0 ? std::exp(log_sum / weight) : 0.0;
}

namespace {

struct Evaluator {
  const Predictor& predict;
  const std::vector<FactorRange>& factors;
  const std::vector<Goal>& goals;
  std::vector<double> Natural(const std::vector<double>& unit) const {
    std::vector<double> x(unit.size());
    for (size_t f = 0; f < unit.size(); ++f) {
      x[f] = factors[f].low + std::clamp(unit[f], 0.0, 1.0) * (factors[f].high - factors[f].low);
    }
    return x;
  }
  double D(const std::vector<double>& unit) const {
    return CompositeDesirability(goals, predict(Natural(unit)));
  }
};

// Bounded compass search in the unit box: D is continuous but has kinks (the target's
// corner, the limits), where gradients mislead.
std::vector<double> PatternSearch(const Evaluator& e, std::vector<double> u, double step) {
  double best = e.D(u);
  while (step > 1e-7) {
    bool improved = false;
    for (size_t f = 0; f < u.size(); ++f) {
      for (double sign : {1.0, -1.0}) {
        std::vector<double> trial = u;
        trial[f] = std::clamp(trial[f] + sign * step, 0.0, 1.0);
        const double d = e.D(trial);
        if (d > best) {
          best = d;
          u = trial;
          improved = true;
        }
      }
    }
    if (!improved) step /= 2;
  }
  return u;
}

double Distance(const std::vector<double>& a, const std::vector<double>& b) {
  double s = 0;
  for (size_t k = 0; k < a.size(); ++k) s += (a[k] - b[k]) * (a[k] - b[k]);
  return std::sqrt(s);
}

}  // namespace

absl::StatusOr<std::vector<Solution>> MaximiseDesirability(const Predictor& predict,
                                                           const std::vector<FactorRange>& factors,
                                                           const std::vector<Goal>& goals,
                                                           const OptimizeOptions& options) {
  if (factors.empty()) return absl::InvalidArgumentError("optimize: no factors");
  for (const FactorRange& f : factors) {
    if (!(f.low < f.high)) {
      return absl::InvalidArgumentError(
          absl::StrFormat("factor %s: low=%g must be below high=%g", f.name, f.low, f.high));
    }
  }
  for (const Goal& g : goals) {
    if (absl::Status s = ValidateGoal(g); !s.ok()) return s;
  }
  if (options.grid_points_per_factor < 2 || options.solutions < 1 || options.starts < 1) {
    return absl::InvalidArgumentError("optimize: grid points >= 2, starts >= 1, solutions >= 1");
  }
  const int k = static_cast<int>(factors.size());
  const double cells = std::pow(options.grid_points_per_factor, k);
  if (cells > 5e7) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "optimize: %d points per factor over %d factors is %.3g evaluations; use fewer",
        options.grid_points_per_factor, k, cells));
  }
  const Evaluator e{predict, factors, goals};
  // The grid.
  std::vector<std::pair<double, std::vector<double>>> grid;
  std::vector<int> index(k, 0);
  const double h = 1.0 / (options.grid_points_per_factor - 1);
  while (true) {
    std::vector<double> u(k);
    for (int f = 0; f < k; ++f) u[f] = index[f] * h;
    grid.emplace_back(e.D(u), u);
    int f = k - 1;
    while (f >= 0 && ++index[f] == options.grid_points_per_factor) index[f--] = 0;
    if (f < 0) break;
  }
  std::stable_sort(grid.begin(), grid.end(),
                   [](const auto& a, const auto& b) { return a.first > b.first; });
  // Refine the best distinct grid points.
  std::vector<std::pair<double, std::vector<double>>> refined;
  for (const auto& [d, u] : grid) {
    if (static_cast<int>(refined.size()) >= options.starts || d <= 0.0) break;
    bool near = false;
    for (const auto& r : refined) near = near || Distance(r.second, u) < h * 1.5;
    if (near) continue;
    const std::vector<double> best = PatternSearch(e, u, h);
    refined.emplace_back(e.D(best), best);
  }
  std::stable_sort(refined.begin(), refined.end(),
                   [](const auto& a, const auto& b) { return a.first > b.first; });
  std::vector<Solution> out;
  std::vector<std::vector<double>> taken;
  for (const auto& [d, u] : refined) {
    if (static_cast<int>(out.size()) >= options.solutions) break;
    bool near = false;
    for (const auto& t : taken) near = near || Distance(t, u) < options.distinct;
    if (near) continue;
    taken.push_back(u);
    Solution s;
    s.x = e.Natural(u);
    s.composite = d;
    s.predicted = predict(s.x);
    for (size_t g = 0; g < goals.size(); ++g)
      s.individual.push_back(Desirability(goals[g], s.predicted[g]));
    out.push_back(std::move(s));
  }
  return out;
}

}  // namespace crosscut::analysis
