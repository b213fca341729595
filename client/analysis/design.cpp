#include "client/analysis/design.h"

#include <algorithm>
#include <map>
#include <random>

#include "absl/strings/str_format.h"

namespace crosscut::analysis {

absl::StatusOr<DesignKind> ParseDesignKind(const std::string& name) {
  if (name == "full") return DesignKind::kFullFactorial;
  if (name == "fractional") return DesignKind::kFractionalFactorial;
  if (name == "lhs") return DesignKind::kLatinHypercube;
  return absl::InvalidArgumentError(
      absl::StrFormat("--design=%s must be full, fractional or lhs", name));
}

namespace {

// Generators of the added factors of 2^(k-p) designs of highest resolution (Box, Hunter
// and Hunter, Table 12.15), as bit masks over the base factors.
absl::StatusOr<std::vector<unsigned>> Generators(int k, int p) {
  static const std::map<std::pair<int, int>, std::vector<unsigned>> table = {
      {{3, 1}, {0b11}},                   // C = AB
      {{4, 1}, {0b111}},                  // D = ABC
      {{5, 1}, {0b1111}},                 // E = ABCD
      {{5, 2}, {0b011, 0b101}},           // D = AB, E = AC
      {{6, 1}, {0b11111}},                // F = ABCDE
      {{6, 2}, {0b0111, 0b1110}},         // E = ABC, F = BCD
      {{7, 1}, {0b111111}},               // G = ABCDEF
      {{7, 2}, {0b01111, 0b11011}},       // F = ABCD, G = ABDE
      {{7, 3}, {0b0111, 0b1110, 0b1011}}  // E = ABC, F = BCD, G = ACD
  };
  const auto it = table.find({k, p});
  if (it == table.end()) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "--fraction=%d with %d factors: fractional designs are tabulated for 3 to 7 factors "
        "and a fraction of 1 to 3 that leaves at least 4 runs",
        p, k));
  }
  return it->second;
}

}  // namespace

absl::StatusOr<std::vector<std::vector<double>>> MakeDesign(const std::vector<FactorRange>& factors,
                                                            const DesignOptions& o) {
  const int k = static_cast<int>(factors.size());
  if (k < 1 || k > 12)
    return absl::InvalidArgumentError(absl::StrFormat("factors: %d must be 1 to 12", k));
  for (const FactorRange& f : factors) {
    if (!(f.low < f.high)) {
      return absl::InvalidArgumentError(
          absl::StrFormat("factor %s: low=%g must be below high=%g", f.name, f.low, f.high));
    }
  }
  if (o.centre_points < 0 || o.centre_points > 100) {
    return absl::InvalidArgumentError(
        absl::StrFormat("--centre-points=%d must be in [0, 100]", o.centre_points));
  }
  auto natural = [&](int f, double coded) {  // coded -1 .. 1
    return factors[f].low + (coded + 1.0) / 2.0 * (factors[f].high - factors[f].low);
  };
  std::vector<std::vector<double>> runs;
  if (o.kind == DesignKind::kLatinHypercube) {
    if (o.samples < 2 || o.samples > 10000) {
      return absl::InvalidArgumentError(
          absl::StrFormat("--samples=%d must be in [2, 10000]", o.samples));
    }
    std::mt19937_64 rng(o.seed);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    runs.assign(o.samples, std::vector<double>(k));
    for (int f = 0; f < k; ++f) {
      std::vector<int> strata(o.samples);
      for (int s = 0; s < o.samples; ++s) strata[s] = s;
      std::shuffle(strata.begin(), strata.end(), rng);
      for (int s = 0; s < o.samples; ++s) {
        const double u = (strata[s] + unit(rng)) / o.samples;
        runs[s][f] = factors[f].low + u * (factors[f].high - factors[f].low);
      }
    }
    return runs;
  }
  int base = k;
  std::vector<unsigned> generators;
  if (o.kind == DesignKind::kFractionalFactorial) {
    absl::StatusOr<std::vector<unsigned>> g = Generators(k, o.fraction);
    if (!g.ok()) return g.status();
    generators = *g;
    base = k - o.fraction;
  }
  for (unsigned r = 0; r < (1u << base); ++r) {
    std::vector<double> coded(k);
    for (int f = 0; f < base; ++f) coded[f] = (r >> f) & 1u ? 1.0 : -1.0;
    for (size_t g = 0; g < generators.size(); ++g) {
      double v = 1.0;
      for (int f = 0; f < base; ++f) {
        if ((generators[g] >> f) & 1u) v *= coded[f];
      }
      coded[base + g] = v;
    }
    std::vector<double> x(k);
    for (int f = 0; f < k; ++f) x[f] = natural(f, coded[f]);
    runs.push_back(x);
  }
  for (int c = 0; c < o.centre_points; ++c) {
    std::vector<double> x(k);
    for (int f = 0; f < k; ++f) x[f] = natural(f, 0.0);
    runs.push_back(x);
  }
  return runs;
}

}  // namespace crosscut::analysis
