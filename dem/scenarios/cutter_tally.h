#pragma once
// The cutter's tallies from what a run counted: per size group the lot and the sample, paper
// Eq. 1, the absolute extraction against the ideal increment Q W / V, delimitation and
// retention, and over all groups the grade bias and the mass balance. Pure: no simulation,
// so it is tested against figures worked out by hand.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "dem/scenarios/cutter.h"
#include "dem/scenarios/delimitation.h"

namespace dem::scenario {

// A group's record of its mouth as a run reports it (ScenarioOutcome, the proto, the
// database): the one translation from the live tally, which the estimator without the
// fundamental sampling error reads too (CaptureOf), so a run and its stored result agree.
DelimitationOutcome DelimitationOf(const GroupTally& tally);

// What the mouth decided for a group's particles (see GroupTally's fields of these names).
struct MouthCounts {
  int64_t delimited = 0, ballistic = 0, turned_away_at_edges = 0, turned_away_in_clear = 0,
          gained = 0;
  MouthCounts& operator+=(const MouthCounts& o) {
    delimited += o.delimited;
    ballistic += o.ballistic;
    turned_away_at_edges += o.turned_away_at_edges;
    turned_away_in_clear += o.turned_away_in_clear;
    gained += o.gained;
    return *this;
  }
};

// One size group as a run counted it: what one of its particles is and weighs, and how
// many met each fate (see GroupTally's fields of these names).
struct GroupCounts {
  double ore_diameter_mm = 0.0, simulated_diameter_mm = 0.0;
  double particle_mass_kg = 0.0, grade_g_t = 0.0;
  int64_t inserted = 0, lot = 0, sample = 0, sample_held = 0, reject = 0, left = 0, in_flight = 0,
          on_lips = 0;
  MouthCounts mouth;
};

// One size group's counts in one stroke of a composite (one increment): the unit of the
// delete-one-stroke jackknife and of the stopping rule. A particle belongs to the stroke it
// headed into (ballistic) or passed in (delimited), its lot crossing to the window it fell in.
struct StrokeCounts {
  int64_t lot = 0, sample = 0;
  MouthCounts mouth;
};

// A group's standard errors from the strokes of one run: Eq. 1's delete-one-stroke jackknife
// (unset with fewer than 3 strokes, or where a leave-one-out pool has none of the group in its
// lot), and the estimator without the FSE's counting SE and stroke jackknife. Its reported
// SE is the larger of the two: the counting SE takes the fates as independent, the jackknife
// sees whatever makes them move together, but with few strokes it is itself noisy.
struct StrokeSe {
  std::optional<double> eq1_pct;
  std::optional<double> fse_free_counting_pct, fse_free_stroke_pct;
  std::optional<double> fse_free_pct() const;
};
// `strokes[k][g]`: stroke k, group g; `groups` gives each group's particle mass and the
// particles fed (the stream's composition).
std::vector<StrokeSe> StrokeStandardErrors(const std::vector<GroupCounts>& groups,
                                           const std::vector<std::vector<StrokeCounts>>& strokes);

// The stopping rule's check: whether every group fed has an SE of each estimator asked for
// (a limit > 0) at most that limit. The worst group is the one furthest over its limit.
struct StoppingVerdict {
  bool met = false;
  double largest_se_pct = 0.0;  // the worst group's SE; +inf while not yet estimable
  size_t group = 0;
  std::string estimator;  // "fse_free" or "eq1"
};
StoppingVerdict CheckStoppingRule(const std::vector<GroupCounts>& groups,
                                  const std::vector<StrokeSe>& se, double fse_free_limit_pct,
                                  double eq1_limit_pct);

struct CutterTally {
  std::vector<GroupTally> groups;
  double lot_mass_kg = 0.0, sample_mass_kg = 0.0, ideal_increment_kg = 0.0;
  double lot_grade_g_t = 0.0, sample_grade_g_t = 0.0, grade_bias_pct = 0.0;
  // Every group whose fates (sample + reject + left + in flight) do not add up to the
  // particles inserted; empty when all do.
  std::string unbalanced_groups;
};

// `lot_window_s`: the time the aperture spent over the stream, summed over the strokes; a
// group's mass flow Q_i is its lot mass over it. `ideal_exposure_s`: cuts x W / V, the time
// an ideal cutter's aperture spends over each point of the stream, so Q_i times it is the
// group's share of the ideal increment.
// `strokes` (may be empty: no per-stroke SE) as for StrokeStandardErrors.
CutterTally TallyCutter(const std::vector<GroupCounts>& groups, double lot_window_s,
                        double ideal_exposure_s,
                        const std::vector<std::vector<StrokeCounts>>& strokes = {});

}  // namespace dem::scenario
