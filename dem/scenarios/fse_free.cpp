#include "dem/scenarios/fse_free.h"

#include <algorithm>
#include <cmath>

namespace dem::scenario {
namespace {

// Half a count on each side of a proportion (Jeffreys' prior): a group that lost none of
// its b particles gets the variance of 0.5 losses in b + 1, not zero.
double BinomialVariance(int64_t events, int64_t trials) {
  if (trials <= 0) return 0.0;
  const double p = (static_cast<double>(events) + 0.5) / (static_cast<double>(trials) + 1.0);
  return static_cast<double>(trials) * p * (1.0 - p);
}

// Var(c_i) given the ballistic count: the kept count is ballistic - turned away + gained -
// lost, and the three are counted independently.
double CaptureVariance(const CaptureCounts& g) {
  const double b = static_cast<double>(g.ballistic);
  const int64_t lost = std::max<int64_t>(0, g.delimited - g.sample);
  const double var_kept = BinomialVariance(g.turned_away, g.ballistic) +
                          (static_cast<double>(g.gained) + 0.5) +
                          BinomialVariance(lost, g.delimited);
  return var_kept / (b * b);
}

}  // namespace

CaptureCounts CaptureOf(const DelimitationOutcome& d, int64_t sample_count) {
  return {d.fed_mass_kg,
          d.ballistic_count,
          d.turned_away_at_edges_count + d.turned_away_in_clear_count,
          d.gained_count,
          d.delimited_count,
          sample_count};
}

std::vector<FseFreeGroup> FseFreeExtraction(const std::vector<CaptureCounts>& groups) {
  std::vector<FseFreeGroup> out(groups.size());
  double observed_fed_kg = 0.0;
  for (const CaptureCounts& g : groups)
    if (g.ballistic > 0) observed_fed_kg += g.fed_mass_kg;
  if (!(observed_fed_kg > 0.0)) return out;
  // The ideal increment's capture: sum_j w_j c_j over the groups observed.
  std::vector<double> weight(groups.size(), 0.0), variance(groups.size(), 0.0);
  double mean_capture = 0.0;
  for (size_t j = 0; j < groups.size(); ++j) {
    if (groups[j].ballistic <= 0) continue;
    out[j].capture = static_cast<double>(groups[j].sample) / groups[j].ballistic;
    weight[j] = groups[j].fed_mass_kg / observed_fed_kg;
    variance[j] = CaptureVariance(groups[j]);
    mean_capture += weight[j] * out[j].capture;
  }
  if (!(mean_capture > 0.0)) return out;
  for (size_t i = 0; i < groups.size(); ++i) {
    if (groups[i].ballistic <= 0) continue;
    out[i].extraction_pct = 100.0 * out[i].capture / mean_capture;
    // dE_i/dc_k = 100 (delta_ik / D - c_i w_k / D^2), D = sum_j w_j c_j.
    double var = 0.0;
    for (size_t k = 0; k < groups.size(); ++k) {
      if (groups[k].ballistic <= 0) continue;
      const double d = 100.0 * ((i == k ? 1.0 / mean_capture : 0.0) -
                                out[i].capture * weight[k] / (mean_capture * mean_capture));
      var += d * d * variance[k];
    }
    out[i].se_pct = std::sqrt(var);
  }
  return out;
}

std::vector<CaptureCounts> SumCaptureCounts(const std::vector<std::vector<CaptureCounts>>& runs) {
  std::vector<CaptureCounts> sum;
  for (const std::vector<CaptureCounts>& run : runs) {
    if (sum.empty()) sum.resize(run.size());
    for (size_t g = 0; g < run.size() && g < sum.size(); ++g) {
      sum[g].fed_mass_kg += run[g].fed_mass_kg;
      sum[g].ballistic += run[g].ballistic;
      sum[g].turned_away += run[g].turned_away;
      sum[g].gained += run[g].gained;
      sum[g].delimited += run[g].delimited;
      sum[g].sample += run[g].sample;
    }
  }
  return sum;
}

std::optional<double> JackknifeSe(const std::vector<double>& leave_one_out) {
  const double n = static_cast<double>(leave_one_out.size());
  if (n < 3) return std::nullopt;
  double mean = 0.0, ss = 0.0;
  for (double x : leave_one_out) mean += x / n;
  for (double x : leave_one_out) ss += (x - mean) * (x - mean);
  if (!std::isfinite(ss)) return std::nullopt;
  return std::sqrt((n - 1.0) / n * ss);
}

std::vector<std::optional<double>> FseFreeJackknifeSe(
    const std::vector<std::vector<CaptureCounts>>& runs) {
  const size_t n = runs.size();
  std::vector<std::optional<double>> se(runs.empty() ? 0 : runs.front().size());
  if (n < 3) return se;
  std::vector<std::vector<FseFreeGroup>> leave_one_out;
  for (size_t r = 0; r < n; ++r) {
    std::vector<std::vector<CaptureCounts>> rest;
    for (size_t k = 0; k < n; ++k)
      if (k != r) rest.push_back(runs[k]);
    leave_one_out.push_back(FseFreeExtraction(SumCaptureCounts(rest)));
  }
  for (size_t g = 0; g < se.size(); ++g) {
    std::vector<double> values;
    for (const auto& loo : leave_one_out)
      values.push_back(loo[g].extraction_pct.value_or(std::nan("")));
    se[g] = JackknifeSe(values);
  }
  return se;
}

}  // namespace dem::scenario
