#include "dem/scenarios/cutter_tally.h"

#include "dem/scenarios/fse_free.h"

#include <gtest/gtest.h>

#include <cmath>

namespace dem::scenario {
namespace {

// A made-up run of two size groups, small enough to tally by hand.
//
//   fine:   8 particles of 2 g at 1 g/t. 5 crossed the lip plane in the cut window (the
//           lot: 10 g), 1 ended in the sample (2 g); 4 rejected, 2 left, 1 in flight.
//           At the mouth 3 were heading between the lips; 1 of them struck an edge and 1
//           was turned in the clear, and 1 heading outside was gained: 3 - 2 + 1 = 2
//           delimited.
//   coarse: 3 particles of 16 g at 4 g/t. 2 in the lot (32 g), 1 in the sample (16 g);
//           1 rejected, 1 in flight. 1 heading in, delimited.
//
// Lot 42 g, sample 18 g. The aperture was over the stream for 2 s and one cut of a 60 mm
// aperture at 0.12 m/s exposes each point of the stream for 0.5 s.
constexpr double kLotWindowS = 2.0;
constexpr double kIdealExposureS = 0.06 / 0.12;

std::vector<GroupCounts> TwoGroups() {
  GroupCounts fine;
  fine.ore_diameter_mm = 2.5;
  fine.simulated_diameter_mm = 10.0;
  fine.particle_mass_kg = 0.002;
  fine.grade_g_t = 1.0;
  fine.inserted = 8;
  fine.lot = 5;
  fine.sample = 1;
  fine.reject = 4;
  fine.left = 2;
  fine.in_flight = 1;
  fine.mouth = {.delimited = 2,
                .ballistic = 3,
                .turned_away_at_edges = 1,
                .turned_away_in_clear = 1,
                .gained = 1};
  GroupCounts coarse;
  coarse.ore_diameter_mm = 15.0;
  coarse.simulated_diameter_mm = 60.0;
  coarse.particle_mass_kg = 0.016;
  coarse.grade_g_t = 4.0;
  coarse.inserted = 3;
  coarse.lot = 2;
  coarse.sample = 1;
  coarse.sample_held = 1;
  coarse.reject = 1;
  coarse.in_flight = 1;
  coarse.on_lips = 1;
  coarse.mouth = {.delimited = 1, .ballistic = 1};
  return {fine, coarse};
}

TEST(CutterTally, ExtractionIsTheGroupsShareOfTheSampleOverItsShareOfTheLot) {
  const CutterTally tally = TallyCutter(TwoGroups(), kLotWindowS, kIdealExposureS);
  ASSERT_EQ(tally.groups.size(), 2u);
  const GroupTally& fine = tally.groups[0];
  const GroupTally& coarse = tally.groups[1];
  EXPECT_NEAR(fine.lot_mass_kg, 0.010, 1e-15);
  EXPECT_NEAR(fine.sample_mass_kg, 0.002, 1e-15);
  EXPECT_NEAR(coarse.lot_mass_kg, 0.032, 1e-15);
  EXPECT_NEAR(coarse.sample_mass_kg, 0.016, 1e-15);
  EXPECT_NEAR(tally.lot_mass_kg, 0.042, 1e-15);
  EXPECT_NEAR(tally.sample_mass_kg, 0.018, 1e-15);
  // Shares: fine 10 / 42 of the lot and 2 / 18 of the sample, coarse 32 / 42 and 16 / 18.
  EXPECT_NEAR(fine.lot_percent, 100.0 * 5.0 / 21.0, 1e-12);
  EXPECT_NEAR(fine.sample_percent, 100.0 / 9.0, 1e-12);
  EXPECT_NEAR(coarse.lot_percent, 100.0 * 16.0 / 21.0, 1e-12);
  EXPECT_NEAR(coarse.sample_percent, 100.0 * 8.0 / 9.0, 1e-12);
  // Eq. 1: fine (1/9) / (5/21) = 7/15, coarse (8/9) / (16/21) = 7/6.
  EXPECT_NEAR(fine.extraction_pct, 100.0 * 7.0 / 15.0, 1e-12);
  EXPECT_NEAR(coarse.extraction_pct, 100.0 * 7.0 / 6.0, 1e-12);
}

TEST(CutterTally, AbsoluteExtractionIsDelimitationTimesRetentionAgainstTheIdealIncrement) {
  const CutterTally tally = TallyCutter(TwoGroups(), kLotWindowS, kIdealExposureS);
  const GroupTally& fine = tally.groups[0];
  const GroupTally& coarse = tally.groups[1];
  // Q W / V: the lot's 42 g over 2 s, times 0.5 s.
  EXPECT_NEAR(tally.ideal_increment_kg, 0.0105, 1e-15);
  EXPECT_NEAR(fine.ideal_mass_kg, 0.0025, 1e-15);   // 10 g / 2 s x 0.5 s
  EXPECT_NEAR(coarse.ideal_mass_kg, 0.008, 1e-15);  // 32 g / 2 s x 0.5 s
  // Fine: 2 delimited (4 g) of an ideal 2.5 g, of which the cutter kept 1: 160 % x 50 %.
  EXPECT_NEAR(fine.delimitation_pct, 160.0, 1e-9);
  EXPECT_EQ(fine.retention_pct, 50.0);
  EXPECT_NEAR(fine.absolute_extraction_pct, 80.0, 1e-9);
  // Coarse: 1 delimited (16 g) of an ideal 8 g, and kept: 200 % x 100 %.
  EXPECT_NEAR(coarse.delimitation_pct, 200.0, 1e-9);
  EXPECT_EQ(coarse.retention_pct, 100.0);
  EXPECT_NEAR(coarse.absolute_extraction_pct, 200.0, 1e-9);
}

TEST(CutterTally, GradeBiasIsTheSampleGradesDepartureFromTheLotGrade) {
  const CutterTally tally = TallyCutter(TwoGroups(), kLotWindowS, kIdealExposureS);
  // Lot (10 x 1 + 32 x 4) / 42 = 23/7 g/t, sample (2 x 1 + 16 x 4) / 18 = 11/3 g/t.
  EXPECT_NEAR(tally.lot_grade_g_t, 23.0 / 7.0, 1e-12);
  EXPECT_NEAR(tally.sample_grade_g_t, 11.0 / 3.0, 1e-12);
  // (11/3 - 23/7) / (23/7) = 8/69.
  EXPECT_NEAR(tally.grade_bias_pct, 100.0 * 8.0 / 69.0, 1e-9);
}

TEST(CutterTally, EveryCountIsCarriedOverAndTheBalanceClosesWhenEachParticleHasOneFate) {
  const CutterTally tally = TallyCutter(TwoGroups(), kLotWindowS, kIdealExposureS);
  EXPECT_EQ(tally.unbalanced_groups, "");
  const GroupTally& fine = tally.groups[0];
  EXPECT_EQ(fine.ore_diameter_mm, 2.5);
  EXPECT_EQ(fine.simulated_diameter_mm, 10.0);
  EXPECT_EQ(fine.inserted_count, 8);
  EXPECT_EQ(fine.reject_count, 4);
  EXPECT_EQ(fine.left_count, 2);
  EXPECT_EQ(fine.in_flight_count, 1);
  EXPECT_EQ(fine.delimited_count, 2);
  EXPECT_EQ(fine.ballistic_count, 3);
  EXPECT_EQ(fine.turned_away_at_edges_count, 1);
  EXPECT_EQ(fine.turned_away_in_clear_count, 1);
  EXPECT_EQ(fine.gained_count, 1);
  const GroupTally& coarse = tally.groups[1];
  EXPECT_EQ(coarse.sample_held_count, 1);
  EXPECT_EQ(coarse.on_lips_count, 1);
}

TEST(CutterTally, AGroupWhoseFatesMissAParticleIsNamedInTheBalanceNote) {
  std::vector<GroupCounts> groups = TwoGroups();
  groups[1].inserted = 4;  // one coarse particle more than its fates account for
  const CutterTally tally = TallyCutter(groups, kLotWindowS, kIdealExposureS);
  EXPECT_EQ(tally.unbalanced_groups,
            "group 2 (15 mm): inserted 4 but sample + reject + left + in flight = 3; ");
}

TEST(CutterTally, AGroupWithNothingDelimitedHasNoRetentionAndNoSampleMeansNoExtraction) {
  std::vector<GroupCounts> groups = TwoGroups();
  for (GroupCounts& g : groups) {
    g.reject += g.sample;
    g.sample = 0;
    g.sample_held = 0;
    g.mouth = {};
  }
  const CutterTally tally = TallyCutter(groups, kLotWindowS, kIdealExposureS);
  for (const GroupTally& g : tally.groups) {
    EXPECT_TRUE(std::isnan(g.retention_pct));
    EXPECT_EQ(g.sample_percent, 0.0);
    EXPECT_EQ(g.extraction_pct, 0.0);
    EXPECT_EQ(g.absolute_extraction_pct, 0.0);
  }
  EXPECT_EQ(tally.sample_grade_g_t, 0.0);
  EXPECT_EQ(tally.grade_bias_pct, -100.0);  // a sample of nothing carries no gold
  // Without a window there is no mass flow, so no ideal increment to set anything against.
  const CutterTally no_window = TallyCutter(TwoGroups(), 0.0, kIdealExposureS);
  EXPECT_EQ(no_window.ideal_increment_kg, 0.0);
  EXPECT_EQ(no_window.groups[0].absolute_extraction_pct, 0.0);
  EXPECT_EQ(no_window.groups[0].delimitation_pct, 0.0);
}

// Three strokes of two groups of 1 kg particles, 100 fed each, 10 of each in every stroke's
// lot and heading between the lips, all delimited; the sample splits 2/8, 5/5 and 8/2. Left
// out in turn, the pooled Eq. 1 of the first group reads 13/20 : 7/20 -> 130 %, then 100 %,
// then 70 %: a jackknife SE of sqrt(2/3 x 1800) = 34.64 %. The capture without the FSE
// moves alike (each stroke delimited what headed in), so its stroke SE is the same.
std::vector<GroupCounts> EvenGroups() {
  GroupCounts g;
  g.particle_mass_kg = 1.0;
  g.inserted = 100;
  return {g, g};
}
std::vector<std::vector<StrokeCounts>> ThreeStrokes() {
  std::vector<std::vector<StrokeCounts>> strokes;
  for (int first : {2, 5, 8}) {
    strokes.emplace_back();
    for (int sample : {first, 10 - first}) {
      StrokeCounts c;
      c.lot = 10;
      c.sample = sample;
      c.mouth = {.delimited = 10, .ballistic = 10};
      strokes.back().push_back(c);
    }
  }
  return strokes;
}

TEST(StrokeStandardErrors, EquationOnesJackknifeLeavesOutOneStrokeAtATime) {
  const std::vector<StrokeSe> se = StrokeStandardErrors(EvenGroups(), ThreeStrokes());
  ASSERT_EQ(se.size(), 2u);
  for (const StrokeSe& g : se) {
    ASSERT_TRUE(g.eq1_pct.has_value());
    EXPECT_NEAR(*g.eq1_pct, std::sqrt(2.0 / 3.0 * 1800.0), 1e-9);
    ASSERT_TRUE(g.fse_free_stroke_pct.has_value());
    EXPECT_NEAR(*g.fse_free_stroke_pct, std::sqrt(2.0 / 3.0 * 1800.0), 1e-9);
  }
}

TEST(StrokeStandardErrors, TheEstimatorWithoutTheFseReportsTheLargerOfCountingAndJackknife) {
  const std::vector<StrokeSe> se = StrokeStandardErrors(EvenGroups(), ThreeStrokes());
  // The counting SE of the summed strokes: 30 ballistic, 30 delimited, 15 kept, each group.
  CaptureCounts summed{100.0, 30, 0, 0, 30, 15};
  const std::vector<FseFreeGroup> counting = FseFreeExtraction({summed, summed});
  ASSERT_TRUE(se[0].fse_free_counting_pct.has_value());
  EXPECT_NEAR(*se[0].fse_free_counting_pct, *counting[0].se_pct, 1e-12);
  EXPECT_LT(*se[0].fse_free_counting_pct, *se[0].fse_free_stroke_pct);
  EXPECT_EQ(se[0].fse_free_pct(), se[0].fse_free_stroke_pct);
  // With two strokes there is no jackknife: the counting SE alone, and Eq. 1 has none.
  std::vector<std::vector<StrokeCounts>> two = ThreeStrokes();
  two.pop_back();
  const std::vector<StrokeSe> few = StrokeStandardErrors(EvenGroups(), two);
  EXPECT_FALSE(few[0].eq1_pct.has_value());
  EXPECT_FALSE(few[0].fse_free_stroke_pct.has_value());
  EXPECT_EQ(few[0].fse_free_pct(), few[0].fse_free_counting_pct);
}

TEST(StrokeStandardErrors, TheTallyCarriesThemBesideEquationOne) {
  std::vector<GroupCounts> groups = EvenGroups();
  for (GroupCounts& g : groups) {
    g.lot = 30;
    g.sample = 15;
    g.reject = 85;
    g.mouth = {.delimited = 30, .ballistic = 30};
  }
  const CutterTally tally = TallyCutter(groups, kLotWindowS, kIdealExposureS, ThreeStrokes());
  EXPECT_NEAR(tally.groups[0].extraction_se_pct, std::sqrt(2.0 / 3.0 * 1800.0), 1e-9);
  EXPECT_NEAR(tally.groups[0].fse_free_extraction_se_pct, std::sqrt(2.0 / 3.0 * 1800.0), 1e-9);
  EXPECT_LT(tally.groups[0].fse_free_counting_se_pct, tally.groups[0].fse_free_extraction_se_pct);
  // Without strokes: no Eq. 1 SE, and the counting SE is the estimator's.
  const CutterTally plain = TallyCutter(groups, kLotWindowS, kIdealExposureS);
  EXPECT_TRUE(std::isnan(plain.groups[0].extraction_se_pct));
  EXPECT_EQ(plain.groups[0].fse_free_extraction_se_pct, plain.groups[0].fse_free_counting_se_pct);
}

TEST(StoppingRule, IsMetWhenEveryFedGroupsSeIsWithinItsLimitAndNamesTheWorstOtherwise) {
  std::vector<GroupCounts> groups(3);
  groups[0].inserted = 5;
  groups[2].inserted = 5;  // group 1 is not in this feed: never judged
  std::vector<StrokeSe> se(3);
  se[0].fse_free_counting_pct = 3.0;
  se[2].fse_free_counting_pct = 4.0;
  StoppingVerdict v = CheckStoppingRule(groups, se, 5.0, 0.0);
  EXPECT_TRUE(v.met);
  EXPECT_EQ(v.group, 2u);
  EXPECT_EQ(v.largest_se_pct, 4.0);
  EXPECT_EQ(v.estimator, "fse_free");
  v = CheckStoppingRule(groups, se, 3.5, 0.0);
  EXPECT_FALSE(v.met);
  EXPECT_EQ(v.group, 2u);
  // An SE not yet estimable (Eq. 1 with no stroke jackknife) is never within a limit.
  v = CheckStoppingRule(groups, se, 5.0, 10.0);
  EXPECT_FALSE(v.met);
  EXPECT_EQ(v.estimator, "eq1");
  EXPECT_TRUE(std::isinf(v.largest_se_pct));
  se[0].eq1_pct = 9.0;
  se[2].eq1_pct = 2.0;
  v = CheckStoppingRule(groups, se, 5.0, 10.0);
  EXPECT_TRUE(v.met);
  EXPECT_EQ(v.group, 0u);  // 9 of its 10 % is further over than 4 of 5 %: 0.9 > 0.8
  EXPECT_EQ(v.estimator, "eq1");
}

}  // namespace
}  // namespace dem::scenario
