#include "dem/scenarios/cutter_tally.h"

#include <limits>

#include "fmt/format.h"

namespace dem::scenario {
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

}  // namespace

CutterTally TallyCutter(const std::vector<GroupCounts>& groups, double lot_window_s,
                        double ideal_exposure_s) {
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
  const double lot_total = all.lot_mass_kg, sample_total = all.sample_mass_kg;
  all.lot_grade_g_t = lot_total > 0 ? lot_grade / lot_total : 0.0;
  all.sample_grade_g_t = sample_total > 0 ? sample_grade / sample_total : 0.0;
  all.grade_bias_pct = all.lot_grade_g_t > 0
                           ? 100.0 * (all.sample_grade_g_t - all.lot_grade_g_t) / all.lot_grade_g_t
                           : 0.0;
  return all;
}

}  // namespace dem::scenario
