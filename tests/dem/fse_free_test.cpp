// Eq. 1 without the fundamental sampling error, against figures worked out by hand.
#include "dem/scenarios/fse_free.h"

#include <gtest/gtest.h>

#include <cmath>

namespace dem::scenario {
namespace {

CaptureCounts Group(double fed_kg, int64_t ballistic, int64_t turned_away, int64_t gained,
                    int64_t sample) {
  return {fed_kg, ballistic, turned_away, gained, ballistic - turned_away + gained, sample};
}

// A cutter that keeps exactly what heads between its lips is correct, however few coarse
// particles the increment happened to hold: the brute-force Eq. 1 of these counts would
// read 1/1 against a stream of 30 % coarse, the estimator reads 100 % in every group.
TEST(FseFreeExtraction, ACutterKeepingEveryBallisticParticleReadsAHundredWhateverItsIncrementHeld) {
  const std::vector<FseFreeGroup> e = FseFreeExtraction(
      {Group(3.0, 1, 0, 0, 1), Group(2.0, 7, 0, 0, 7), Group(5.0, 640, 0, 0, 640)});
  for (const FseFreeGroup& g : e) {
    ASSERT_TRUE(g.extraction_pct);
    EXPECT_DOUBLE_EQ(*g.extraction_pct, 100.0);
    EXPECT_DOUBLE_EQ(g.capture, 1.0);
  }
}

// Two groups fed 1 kg each. A: 10 heading in, 5 turned away, 5 kept (capture 0.5). B: 100
// heading in, all kept. D = 0.5 * 0.5 + 0.5 * 1 = 0.75, so E_A = 66.67 %, E_B = 133.33 %.
// Var(c_A) = [10 * 0.5 * 0.5 (5.5 of 11 turned) + 0.5 (no gain) + 5 * (1/12) * (11/12)
// (no loss of 5)] / 10^2 = 0.0338194; Var(c_B) = [2 * 100 * (0.5/101) * (100.5/101) + 0.5]
// / 100^2 = 0.000148515. dE_A/dc_A = 100 (1/D - c_A w_A / D^2) = 88.889, dE_A/dc_B =
// -100 c_A w_B / D^2 = -44.444: SE(E_A) = sqrt(88.889^2 * 0.0338194 + 44.444^2 *
// 0.000148515) = 16.356 %, and SE(E_B) the same (w E_A + w E_B = 100 ties them).
TEST(FseFreeExtraction, CaptureAndItsCountingErrorPropagateToEquationOneAsWorkedByHand) {
  const std::vector<FseFreeGroup> e =
      FseFreeExtraction({Group(1.0, 10, 5, 0, 5), Group(1.0, 100, 0, 0, 100)});
  ASSERT_TRUE(e[0].extraction_pct && e[1].extraction_pct);
  EXPECT_NEAR(*e[0].extraction_pct, 200.0 / 3.0, 1e-12);
  EXPECT_NEAR(*e[1].extraction_pct, 400.0 / 3.0, 1e-12);
  EXPECT_NEAR(*e[0].se_pct, 16.3557, 1e-4);
  EXPECT_NEAR(*e[1].se_pct, 16.3557, 1e-4);
}

// A group nothing of which headed between the lips has no observed capture: it is left
// unset, and the others are weighed over the groups that were observed.
TEST(FseFreeExtraction, AGroupWithNoBallisticParticleIsUnsetAndTheOthersAreTakenWithoutIt) {
  const std::vector<FseFreeGroup> e = FseFreeExtraction(
      {Group(5.0, 0, 0, 0, 0), Group(1.0, 10, 0, 0, 10), Group(1.0, 10, 0, 0, 5)});
  EXPECT_FALSE(e[0].extraction_pct);
  EXPECT_FALSE(e[0].se_pct);
  // D = 0.5 * 1 + 0.5 * 0.5 = 0.75 (the 5 kg group does not count).
  EXPECT_NEAR(*e[1].extraction_pct, 100.0 / 0.75, 1e-12);
  EXPECT_NEAR(*e[2].extraction_pct, 50.0 / 0.75, 1e-12);
}

// Particles gained from outside the ballistic set raise the capture above one.
TEST(FseFreeExtraction, ParticlesThrownInFromOutsideRaiseTheCaptureAboveOne) {
  const std::vector<FseFreeGroup> e =
      FseFreeExtraction({Group(1.0, 20, 0, 4, 24), Group(1.0, 20, 0, 0, 20)});
  EXPECT_DOUBLE_EQ(e[0].capture, 1.2);
  EXPECT_NEAR(*e[0].extraction_pct, 100.0 * 1.2 / 1.1, 1e-12);
}

// The jackknife takes the runs as the unit: unset below 3 runs; zero for identical runs;
// for three runs whose pooled E_1 leaves out one run at a time as a, b, c it is
// sqrt(2/3 * sum (x - mean)^2).
TEST(FseFreeJackknifeSe, LeavesOutOneRunAtATimeAndNeedsThreeRuns) {
  const std::vector<CaptureCounts> run = {Group(1.0, 10, 2, 0, 8), Group(1.0, 50, 0, 0, 50)};
  EXPECT_FALSE(FseFreeJackknifeSe({run, run})[0]);
  const auto same = FseFreeJackknifeSe({run, run, run});
  ASSERT_TRUE(same[0]);
  EXPECT_DOUBLE_EQ(*same[0], 0.0);

  const std::vector<CaptureCounts> worse = {Group(1.0, 10, 6, 0, 4), Group(1.0, 50, 0, 0, 50)};
  const std::vector<std::vector<CaptureCounts>> runs = {run, run, worse};
  const auto se = FseFreeJackknifeSe(runs);
  // Leaving out a `run`: pooled capture of group 1 is 12/20 = 0.6 -> E_1 = 60 / 0.8 = 75.
  // Leaving out `worse`: 16/20 = 0.8 -> E_1 = 80 / 0.9 = 88.889.
  const double a = 75.0, c = 80.0 / 0.9, mean = (2 * a + c) / 3;
  const double expected = std::sqrt(2.0 / 3.0 * (2 * std::pow(a - mean, 2) + std::pow(c - mean, 2)));
  ASSERT_TRUE(se[0]);
  EXPECT_NEAR(*se[0], expected, 1e-12);
}

}  // namespace
}  // namespace dem::scenario
