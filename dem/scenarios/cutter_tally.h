#pragma once
// The cutter's tallies from what a run counted: per size group the lot and the sample, paper
// Eq. 1, the absolute extraction against the ideal increment Q W / V, delimitation and
// retention, and over all groups the grade bias and the mass balance. Pure: no simulation,
// so it is tested against figures worked out by hand.
#include <cstdint>
#include <string>
#include <vector>

#include "dem/scenarios/cutter.h"

namespace dem::scenario {

// What the mouth decided for a group's particles (see GroupTally's fields of these names).
struct MouthCounts {
  int64_t delimited = 0, ballistic = 0, turned_away_at_edges = 0, turned_away_in_clear = 0,
          gained = 0;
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
CutterTally TallyCutter(const std::vector<GroupCounts>& groups, double lot_window_s,
                        double ideal_exposure_s);

}  // namespace dem::scenario
