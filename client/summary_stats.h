#pragma once
// Mean, sample standard deviation and the 95 % Student t quantile for replicate tables.
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "fmt/format.h"

namespace crosscut {

struct MeanSd {
  double mean = 0.0, sd = 0.0;
};
// Non-finite values (a replicate that gave no measurement) are left out.
inline MeanSd Summarise(const std::vector<double>& values) {
  std::vector<double> v;
  for (double x : values) {
    if (std::isfinite(x)) v.push_back(x);
  }
  MeanSd m;
  if (v.empty()) return {std::nan(""), std::nan("")};
  for (double x : v) m.mean += x / v.size();
  if (v.size() > 1) {
    for (double x : v) m.sd += (x - m.mean) * (x - m.mean);
    m.sd = std::sqrt(m.sd / (v.size() - 1));
  }
  return m;
}

// Two-sided 95 % Student t quantile for n - 1 degrees of freedom.
inline double StudentT95(int n) {
  static const double table[] = {0,     12.706, 4.303, 3.182, 2.776, 2.571, 2.447,
                                 2.365, 2.306,  2.262, 2.228, 2.201, 2.179, 2.160,
                                 2.145, 2.131,  2.120, 2.110, 2.101, 2.093, 2.086};
  const int dof = n - 1;
  return dof < 1 ? 0.0 : dof <= 20 ? table[dof] : 1.96 + 2.4 / dof;
}

// Below this many lot particles behind a size group's extraction, one particle more or
// less moves it by 10 % or more (a lot of one particle reads 133 %): tables mark such a
// figure rather than hide it (docs/cutter.md).
inline constexpr int64_t kFewParticles = 10;

// A JSON number, or null for NaN and infinities.
inline std::string JsonNumber(double v) { return std::isfinite(v) ? fmt::format("{}", v) : "null"; }

}  // namespace crosscut
