#include "dem/scenarios/cutter_tally.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>

#include "absl/strings/str_format.h"
#include "dem/scenarios/fse_free.h"
#include "fmt/format.h"

namespace dem::scenario {

DelimitationOutcome DelimitationOf(const GroupTally& t) {
  return {t.ideal_mass_kg,   t.delimited_count * t.particle_mass_kg, t.delimited_count,
          t.ballistic_count, t.turned_away_at_edges_count,           t.turned_away_in_clear_count,
          t.gained_count,    t.inserted_count * t.particle_mass_kg};
}

namespace {

GroupTally CountedGroup(const GroupCounts& c) {
  GroupTally t;
  t.ore_diameter_mm = c.ore_diameter_mm;
  t.simulated_diameter_mm = c.simulated_diameter_mm;
  t.particle_mass_kg = c.particle_mass_kg;
  t.grade_g_t = c.grade_g_t;
  t.inserted_count = c.inserted;
  t.lot_count = c.lot;
  t.sample_count = c.sample;
  t.delimited_count = c.mouth.delimited;
  t.ballistic_count = c.mouth.ballistic;
  t.turned_away_at_edges_count = c.mouth.turned_away_at_edges;
  t.turned_away_in_clear_count = c.mouth.turned_away_in_clear;
  t.gained_count = c.mouth.gained;
  t.sample_held_count = c.sample_held;
  t.reject_count = c.reject;
  t.left_count = c.left;
  t.in_flight_count = c.in_flight;
  t.on_lips_count = c.on_lips;
  // A group's particles weigh alike: its masses are counts times one particle's mass.
  t.lot_mass_kg = c.lot * c.particle_mass_kg;
  t.sample_mass_kg = c.sample * c.particle_mass_kg;
  return t;
}

// The group's shares of the lot and the sample, Eq. 1, and its figures against the ideal.
void AddRatios(GroupTally& t, const CutterTally& all, double lot_window_s,
               double ideal_exposure_s) {
  t.lot_percent = all.lot_mass_kg > 0 ? 100.0 * t.lot_mass_kg / all.lot_mass_kg : 0.0;
  t.sample_percent = all.sample_mass_kg > 0 ? 100.0 * t.sample_mass_kg / all.sample_mass_kg : 0.0;
  t.extraction_pct = t.lot_percent > 0 ? 100.0 * t.sample_percent / t.lot_percent : 0.0;
  const double ideal = lot_window_s > 0 ? t.lot_mass_kg / lot_window_s * ideal_exposure_s : 0.0;
  t.ideal_mass_kg = ideal;
  t.absolute_extraction_pct = ideal > 0 ? 100.0 * t.sample_mass_kg / ideal : 0.0;
  const double delimited_kg = t.delimited_count * t.particle_mass_kg;
  t.delimitation_pct = ideal > 0 ? 100.0 * delimited_kg / ideal : 0.0;
  // Undefined, not 0 %, when nothing was delimited: the cutter lost nothing it took. The
  // ratio of counts is the ratio of masses, and a cutter that kept all it delimited reads
  // 100 exactly, not 100.00000000000001.
  t.retention_pct = t.delimited_count > 0
                        ? 100.0 * static_cast<double>(t.sample_count) / t.delimited_count
                        : std::numeric_limits<double>::quiet_NaN();
}

double OrNan(const std::optional<double>& value) {
  return value.value_or(std::numeric_limits<double>::quiet_NaN());
}

// The groups' counts at the mouth, what the estimator without the fundamental sampling
// error reads: through the reported record, so a run and its stored result give one figure.
std::vector<CaptureCounts> Captures(const std::vector<GroupTally>& groups) {
  std::vector<CaptureCounts> out;
  for (const GroupTally& t : groups) out.push_back(CaptureOf(DelimitationOf(t), t.sample_count));
  return out;
}

// One unit of a pool (a run, or a stroke of one run): each group's lot and sample mass.
struct LotAndSample {
  double lot_kg = 0.0, sample_kg = 0.0;
};
using PoolUnits = std::vector<std::vector<LotAndSample>>;  // [unit][group]

// Eq. 1 of the summed lot and sample of every unit but `skip` (units.size(): none skipped),
// per group; NaN where the pooled lot holds none of the group.
std::vector<double> PooledEquationOne(const PoolUnits& units, size_t skip) {
  const size_t n_groups = units.front().size();
  std::vector<double> lot(n_groups, 0.0), sample(n_groups, 0.0);
  double lot_all = 0.0, sample_all = 0.0;
  for (size_t k = 0; k < units.size(); ++k) {
    if (k == skip) continue;
    for (size_t g = 0; g < n_groups; ++g) {
      lot[g] += units[k][g].lot_kg;
      sample[g] += units[k][g].sample_kg;
      lot_all += units[k][g].lot_kg;
      sample_all += units[k][g].sample_kg;
    }
  }
  std::vector<double> out(n_groups, std::numeric_limits<double>::quiet_NaN());
  for (size_t g = 0; g < n_groups; ++g)
    if (lot[g] > 0 && sample_all > 0) out[g] = 100.0 * (sample[g] / sample_all) / (lot[g] / lot_all);
  return out;
}

// The delete-one-unit jackknife SE of the pooled Eq. 1, per group.
std::vector<std::optional<double>> EquationOneJackknifeSe(const PoolUnits& units) {
  const size_t n_groups = units.empty() ? 0 : units.front().size();
  std::vector<std::vector<double>> loo;  // by unit left out
  for (size_t r = 0; r < units.size(); ++r) loo.push_back(PooledEquationOne(units, r));
  std::vector<std::optional<double>> se(n_groups);
  for (size_t g = 0; g < n_groups; ++g) {
    std::vector<double> values;
    for (const auto& e : loo) values.push_back(e[g]);
    se[g] = JackknifeSe(values);
  }
  return se;
}

PoolUnits RunsAsUnits(const std::vector<CutterResult>& runs) {
  PoolUnits units;
  for (const CutterResult& run : runs) {
    units.emplace_back();
    for (const GroupTally& t : run.groups) units.back().push_back({t.lot_mass_kg, t.sample_mass_kg});
  }
  return units;
}

}  // namespace

std::optional<double> StrokeSe::fse_free_pct() const {
  if (!fse_free_counting_pct) return fse_free_stroke_pct;
  if (!fse_free_stroke_pct) return fse_free_counting_pct;
  return std::max(*fse_free_counting_pct, *fse_free_stroke_pct);
}

std::vector<StrokeSe> StrokeStandardErrors(const std::vector<GroupCounts>& groups,
                                           const std::vector<std::vector<StrokeCounts>>& strokes) {
  std::vector<StrokeSe> se(groups.size());
  if (strokes.empty()) return se;
  PoolUnits units;
  std::vector<std::vector<CaptureCounts>> captures;
  // Every stroke draws on one stream: the composition's weights are the run's, split evenly.
  const double share = 1.0 / static_cast<double>(strokes.size());
  for (const std::vector<StrokeCounts>& stroke : strokes) {
    units.emplace_back();
    captures.emplace_back();
    for (size_t g = 0; g < groups.size(); ++g) {
      const StrokeCounts c = g < stroke.size() ? stroke[g] : StrokeCounts{};
      const double mass = groups[g].particle_mass_kg;
      units.back().push_back({c.lot * mass, c.sample * mass});
      captures.back().push_back({groups[g].inserted * mass * share, c.mouth.ballistic,
                                 c.mouth.turned_away_at_edges + c.mouth.turned_away_in_clear,
                                 c.mouth.gained, c.mouth.delimited, c.sample});
    }
  }
  const std::vector<std::optional<double>> eq1 = EquationOneJackknifeSe(units);
  const std::vector<FseFreeGroup> counting = FseFreeExtraction(SumCaptureCounts(captures));
  const std::vector<std::optional<double>> stroke = FseFreeJackknifeSe(captures);
  for (size_t g = 0; g < groups.size(); ++g) {
    se[g].eq1_pct = eq1[g];
    se[g].fse_free_counting_pct = counting[g].se_pct;
    se[g].fse_free_stroke_pct = stroke[g];
  }
  return se;
}

StoppingVerdict CheckStoppingRule(const std::vector<GroupCounts>& groups,
                                  const std::vector<StrokeSe>& se, double fse_free_limit_pct,
                                  double eq1_limit_pct) {
  StoppingVerdict verdict;
  verdict.met = true;
  double worst_ratio = -1.0;
  const auto judge = [&](size_t g, const std::optional<double>& value, double limit,
                         const char* estimator) {
    if (limit <= 0.0) return;
    const double v = value.value_or(std::numeric_limits<double>::infinity());
    if (!(v <= limit)) verdict.met = false;
    const double ratio = std::isnan(v) ? std::numeric_limits<double>::infinity() : v / limit;
    if (ratio > worst_ratio) {
      worst_ratio = ratio;
      verdict.largest_se_pct = std::isnan(v) ? std::numeric_limits<double>::infinity() : v;
      verdict.group = g;
      verdict.estimator = estimator;
    }
  };
  for (size_t g = 0; g < groups.size() && g < se.size(); ++g) {
    if (groups[g].inserted <= 0) continue;  // not in this ore's feed
    judge(g, se[g].fse_free_pct(), fse_free_limit_pct, "fse_free");
    judge(g, se[g].eq1_pct, eq1_limit_pct, "eq1");
  }
  return verdict;
}

CutterTally TallyCutter(const std::vector<GroupCounts>& groups, double lot_window_s,
                        double ideal_exposure_s,
                        const std::vector<std::vector<StrokeCounts>>& strokes) {
  CutterTally all;
  double lot_grade = 0.0, sample_grade = 0.0;  // mass times grade
  for (size_t g = 0; g < groups.size(); ++g) {
    const GroupTally t = CountedGroup(groups[g]);
    all.lot_mass_kg += t.lot_mass_kg;
    all.sample_mass_kg += t.sample_mass_kg;
    lot_grade += t.lot_mass_kg * t.grade_g_t;
    sample_grade += t.sample_mass_kg * t.grade_g_t;
    const int64_t accounted = t.sample_count + t.reject_count + t.left_count + t.in_flight_count;
    if (accounted != t.inserted_count) {
      all.unbalanced_groups +=
          fmt::format("group {} ({} mm): inserted {} but sample + reject + left + in flight = {}; ",
                      g + 1, t.ore_diameter_mm, t.inserted_count, accounted);
    }
    all.groups.push_back(t);
  }
  all.ideal_increment_kg =
      lot_window_s > 0.0 ? all.lot_mass_kg / lot_window_s * ideal_exposure_s : 0.0;
  for (GroupTally& t : all.groups) AddRatios(t, all, lot_window_s, ideal_exposure_s);
  const std::vector<FseFreeGroup> fse_free = FseFreeExtraction(Captures(all.groups));
  const std::vector<StrokeSe> by_stroke = StrokeStandardErrors(groups, strokes);
  for (size_t g = 0; g < all.groups.size(); ++g) {
    GroupTally& t = all.groups[g];
    t.fse_free_extraction_pct = OrNan(fse_free[g].extraction_pct);
    t.fse_free_counting_se_pct = OrNan(fse_free[g].se_pct);
    t.fse_free_stroke_se_pct = OrNan(by_stroke[g].fse_free_stroke_pct);
    t.fse_free_extraction_se_pct =
        OrNan(StrokeSe{std::nullopt, fse_free[g].se_pct, by_stroke[g].fse_free_stroke_pct}
                  .fse_free_pct());
    t.extraction_se_pct = OrNan(by_stroke[g].eq1_pct);
  }
  const double lot_total = all.lot_mass_kg, sample_total = all.sample_mass_kg;
  all.lot_grade_g_t = lot_total > 0 ? lot_grade / lot_total : 0.0;
  all.sample_grade_g_t = sample_total > 0 ? sample_grade / sample_total : 0.0;
  all.grade_bias_pct = all.lot_grade_g_t > 0
                           ? 100.0 * (all.sample_grade_g_t - all.lot_grade_g_t) / all.lot_grade_g_t
                           : 0.0;
  return all;
}

absl::StatusOr<std::vector<PooledGroupTally>> PoolCutterRuns(
    const std::vector<CutterResult>& runs) {
  std::vector<PooledGroupTally> pooled;
  if (runs.empty()) return pooled;
  const size_t n_groups = runs.front().groups.size();
  pooled.resize(n_groups);
  double lot_all_kg = 0.0, sample_all_kg = 0.0;
  for (size_t k = 0; k < runs.size(); ++k) {
    const CutterResult& run = runs[k];
    if (run.groups.size() != n_groups)
      return absl::InvalidArgumentError(
          absl::StrFormat("pooling cutter runs: run %d has %d size groups, run 0 has %d", k,
                          run.groups.size(), n_groups));
    for (size_t g = 0; g < n_groups; ++g) {
      const GroupTally& t = run.groups[g];
      PooledGroupTally& p = pooled[g];
      if (k == 0) {
        p.ore_diameter_mm = t.ore_diameter_mm;
        p.simulated_diameter_mm = t.simulated_diameter_mm;
      }
      if (t.ore_diameter_mm != p.ore_diameter_mm)
        return absl::InvalidArgumentError(
            absl::StrFormat("pooling cutter runs: group %d of run %d is %g mm, of run 0 %g mm", g,
                            k, t.ore_diameter_mm, p.ore_diameter_mm));
      p.lot_count += t.lot_count;
      p.delimited_count += t.delimited_count;
      p.sample_count += t.sample_count;
      p.ballistic_count += t.ballistic_count;
      p.turned_away_at_edges_count += t.turned_away_at_edges_count;
      p.turned_away_in_clear_count += t.turned_away_in_clear_count;
      p.gained_count += t.gained_count;
      p.lot_mass_kg += t.lot_mass_kg;
      p.sample_mass_kg += t.sample_mass_kg;
    }
    lot_all_kg += run.lot_mass_kg;
    sample_all_kg += run.sample_mass_kg;
  }
  const std::vector<std::optional<double>> jackknife_eq1 = EquationOneJackknifeSe(RunsAsUnits(runs));
  for (size_t g = 0; g < n_groups; ++g)
    pooled[g].extraction_jackknife_se_pct = OrNan(jackknife_eq1[g]);
  std::vector<std::vector<CaptureCounts>> captures;
  for (const CutterResult& run : runs) captures.push_back(Captures(run.groups));
  const std::vector<FseFreeGroup> fse_free = FseFreeExtraction(SumCaptureCounts(captures));
  const std::vector<std::optional<double>> jackknife = FseFreeJackknifeSe(captures);
  for (size_t g = 0; g < n_groups; ++g) {
    pooled[g].fse_free_extraction_pct = OrNan(fse_free[g].extraction_pct);
    pooled[g].fse_free_extraction_se_pct = OrNan(fse_free[g].se_pct);
    pooled[g].fse_free_extraction_jackknife_se_pct = OrNan(jackknife[g]);
  }
  for (PooledGroupTally& p : pooled) {
    p.extraction_pct =
        p.lot_mass_kg > 0 && sample_all_kg > 0
            ? 100.0 * (p.sample_mass_kg / sample_all_kg) / (p.lot_mass_kg / lot_all_kg)
            : 0.0;
    p.retention_pct = p.delimited_count > 0
                          ? 100.0 * static_cast<double>(p.sample_count) / p.delimited_count
                          : std::numeric_limits<double>::quiet_NaN();
  }
  return pooled;
}

}  // namespace dem::scenario
