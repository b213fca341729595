#pragma once
// The cutter's correctness without Gy's fundamental sampling error (docs/cutter.md, "Eq. 1
// without the fundamental sampling error"). Eq. 1 compares the sample with the lot, and
// both carry the chance of which coarse particles happened to fall in the increment. The
// mouth's account separates that chance from what the cutter did: of the particles heading
// between the lips (ballistic: Gy's correct delimitation, particle by particle), the
// cutter kept a fraction, its capture c_i = sample_i / ballistic_i, which is delimitation
// (delimited / ballistic) times retention (sample / delimited). On an ideally mixed
// increment, one with the stream's own composition w_i, Eq. 1 would read
//
//   E_i = 100 c_i / sum_j w_j c_j.
//
// Pure: counts in, figures out, tested by hand (tests/dem/fse_free_test.cpp).
#include <cstdint>
#include <optional>
#include <vector>

#include "dem/scenarios/delimitation.h"

namespace dem::scenario {

// One size group's counts at the mouth, from one run or summed over strokes and runs.
struct CaptureCounts {
  double fed_mass_kg = 0.0;  // what the feed put on the belt: the stream's composition
  int64_t ballistic = 0;     // heading between the lips from 2 d_max above
  int64_t turned_away = 0;   // heading in, never passed between the lips (edges + clear)
  int64_t gained = 0;        // heading outside, passed between the lips all the same
  int64_t delimited = 0;     // passed between the lips: ballistic - turned away + gained
  int64_t sample = 0;        // kept: ended in the cutter or its receptacle
};

// A group's counts from a run's delimitation record and its sample count.
CaptureCounts CaptureOf(const DelimitationOutcome& delimitation, int64_t sample_count);

struct FseFreeGroup {
  // Unset for a group with no ballistic particle: its capture is not observed, and the
  // other groups' figures are then taken over the groups that were.
  std::optional<double> extraction_pct;
  // From the fates' counting noise given the ballistic counts: turned away and lost after
  // delimitation as binomial, gained as Poisson, each with half a count added so that a
  // group with no loss observed is not given an SE of zero; propagated to E_i by the delta
  // method over every group's capture.
  std::optional<double> se_pct;
  double capture = 0.0;  // c_i = sample / ballistic (0 when unset)
};

// E_i and its counting SE for each group of one run or of summed counts.
std::vector<FseFreeGroup> FseFreeExtraction(const std::vector<CaptureCounts>& groups);

// Sums runs (or strokes) group by group; every run must list the same groups.
std::vector<CaptureCounts> SumCaptureCounts(const std::vector<std::vector<CaptureCounts>>& runs);

// The delete-one jackknife SE, sqrt((n - 1) / n sum (x_r - mean)^2), of an estimate whose
// leave-one-out values are `leave_one_out` (n of them); unset below 3 or if any is NaN.
std::optional<double> JackknifeSe(const std::vector<double>& leave_one_out);

// The delete-one-run jackknife SE of the pooled E_i: it takes the runs as the unit, so
// whatever makes particles' fates move together (a cluster turned away at once, the
// stream's slow swings) is in it. Unset with fewer than 3 runs, or where a leave-one-out
// pool has no ballistic particle of the group.
std::vector<std::optional<double>> FseFreeJackknifeSe(
    const std::vector<std::vector<CaptureCounts>>& runs);

}  // namespace dem::scenario
