#pragma once
// Derringer-Suich desirability (target is best), the composite desirability D, and its
// global maximisation over a box of factors, as the paper's Tables 5 and 6 used it.
#include <functional>
#include <string>
#include <vector>

#include "absl/status/statusor.h"

namespace crosscut::analysis {

struct Goal {
  std::string response;
  double low = 0, target = 0, high = 0;     // d = 0 outside [low, high], 1 at target
  double shape_below = 1, shape_above = 1;  // Minitab's "weight": exponents of the two ramps
  double importance = 1;                    // exponent in the composite
};

// Checks low < target < high, shapes in [0.1, 10] and importance in [0.1, 10], by name.
absl::Status ValidateGoal(const Goal& goal);
double Desirability(const Goal& goal, double y);
// The importance-weighted geometric mean of the individual desirabilities.
double CompositeDesirability(const std::vector<Goal>& goals, const std::vector<double>& responses);

struct FactorRange {
  std::string name;
  double low = 0, high = 0;
};

struct Solution {
  std::vector<double> x;           // natural units
  double composite = 0;            // D
  std::vector<double> predicted;   // per goal
  std::vector<double> individual;  // d per goal
};

struct OptimizeOptions {
  int grid_points_per_factor = 41;  // the global search: D on a full grid of the box
  int starts = 40;                  // best grid points refined by a bounded pattern search
  int solutions = 3;                // distinct solutions returned, best first
  double distinct = 0.05;           // solutions at least this far apart (box-normalised)
};

using Predictor = std::function<std::vector<double>(const std::vector<double>&)>;

// The k best distinct maxima of D over the box: a grid search followed by a pattern
// search from each of the best grid points, so D is maximised globally, not from one
// start. Refused when the box or the goals are invalid.
absl::StatusOr<std::vector<Solution>> MaximiseDesirability(const Predictor& predict,
                                                           const std::vector<FactorRange>& factors,
                                                           const std::vector<Goal>& goals,
                                                           const OptimizeOptions& options);

}  // namespace crosscut::analysis
