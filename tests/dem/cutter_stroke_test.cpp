#include "dem/scenarios/cutter_stroke.h"

#include <gtest/gtest.h>

namespace dem::scenario {
namespace {

// A 1 m/s cutter with 10 m/s^2 starts (0.1 s and 0.05 m to full speed), parked at x = 0 with
// a 0.1 m reach and a 0.05 m half aperture, over a stream from x = 0.5 to 0.6 m. A stroke
// cruises from 0.5 - 0.02 - 0.1 = 0.38 m to 0.6 + 0.02 + 0.1 = 0.72 m; the leg is 0.77 m,
// 0.87 s with its start and stop; strokes are 0.92 s apart.
StrokePlan ThreeStrokes() {
  StrokeSetting setting;
  setting.stream_x_min = 0.5;
  setting.stream_x_max = 0.6;
  setting.x_park = 0.0;
  setting.reach = 0.1;
  setting.half_aperture = 0.05;
  setting.cuts = 3;
  double shortfall = 0.0;
  absl::StatusOr<StrokePlan> plan =
      PlanStrokes(1.0, setting, MakeCutterDrive(100.0, 10.0), 0.1, &shortfall);
  EXPECT_TRUE(plan.ok()) << plan.status();
  return *plan;
}

TEST(CutterTrack, AnEventBelongsToTheStrokeWhoseWindowHoldsItOrIsNearest) {
  CutterTrack track(0.0);
  track.Start(ThreeStrokes());
  const auto& w = track.plan().windows;
  ASSERT_EQ(w.size(), 3u);
  // Stroke 1's aperture is over the stream from 0.45 to 0.65 m: 0.1 s + 0.40 s after the
  // start, for 0.2 s.
  EXPECT_NEAR(w[0].first, 1.5, 1e-12);
  EXPECT_NEAR(w[0].second, 1.7, 1e-12);
  EXPECT_EQ(track.StrokeAt(0.0), 0);
  EXPECT_EQ(track.StrokeAt(1.6), 0);
  EXPECT_EQ(track.StrokeAt(w[0].second + 0.1), 0);
  EXPECT_EQ(track.StrokeAt(w[1].first - 0.1), 1);
  EXPECT_EQ(track.StrokeAt(w[2].second + 5.0), 2);
}

TEST(CutterTrack, EndingAfterAStrokeKeepsItsWindowsAndStopsWhereThatStrokeStopped) {
  CutterTrack track(0.0);
  track.Start(ThreeStrokes());
  const double period = 0.87 + kReversalDwell;
  EXPECT_NEAR(track.plan().StrokeStop(1), 1.0 + 0.87, 1e-12);
  EXPECT_NEAR(track.plan().stop_time, 1.0 + 3 * period - kReversalDwell, 1e-12);
  const double x_after_two = track.X(1.0 + 2 * period - 0.01);  // in the dwell, back home
  EXPECT_NEAR(x_after_two, 0.0, 1e-12);
  track.EndAfterStroke(2);
  ASSERT_EQ(track.plan().windows.size(), 2u);
  EXPECT_NEAR(track.plan().stop_time, 1.0 + 2 * period - kReversalDwell, 1e-12);
  EXPECT_NEAR(track.X(1.0 + 2 * period + 0.5), 0.0, 1e-12);  // stroke 3 never starts
  EXPECT_EQ(track.StrokeAt(1.0 + 10.0), 1);
  EXPECT_FALSE(track.InWindow(1.0 + 2 * period + 0.5));
}

}  // namespace
}  // namespace dem::scenario
