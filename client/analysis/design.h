#pragma once
// Designs of experiments over factor ranges, in natural units: two-level full and
// fractional factorials with optional centre points (as the paper's 2^3), and Latin
// hypercubes.
#include <cstdint>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "client/analysis/desirability.h"

namespace crosscut::analysis {

enum class DesignKind { kFullFactorial, kFractionalFactorial, kLatinHypercube };
absl::StatusOr<DesignKind> ParseDesignKind(const std::string& name);  // full, fractional, lhs

struct DesignOptions {
  DesignKind kind = DesignKind::kFullFactorial;
  int centre_points = 0;  // runs at the centre of the box, added to a factorial
  int fraction = 1;       // 2^(k - fraction) runs for a fractional factorial
  int samples = 10;       // Latin hypercube runs
  uint64_t seed = 1;
};

// One row per run, one column per factor. Factorial runs in standard order (the first
// factor alternating fastest).
absl::StatusOr<std::vector<std::vector<double>>> MakeDesign(const std::vector<FactorRange>& factors,
                                                            const DesignOptions& options);

}  // namespace crosscut::analysis
