#pragma once
// The cutter's motion (docs/cutter.md, "Motion"): parked upstream of the stream, it waits
// for the pilot to locate the stream, then crosses it `cuts` times, reversing after each
// stroke as a reversing sampler does. Each stroke holds full speed from the leading lip's
// outer edge reaching the stream to the trailing lip's leaving it, so that Gy's rule of
// constant speed holds for the whole cutter.
#include <utility>
#include <vector>

#include "absl/status/statusor.h"
#include "dem/walls.h"

namespace dem::scenario {

// Rest between a stroke's stop and the reverse stroke's start, as a sampler's drive pauses.
constexpr double kReversalDwell = 0.05;  // s
// The lips' outer edges are at full speed this far before the stream and still this far
// after it.
constexpr double kStreamClearance = 0.02;  // m

struct CutterDrive {
  double speed = 0.0;           // Vmax, m/s
  double acceleration = 0.0;    // start and stop, m/s^2
  double accel_distance = 0.0;  // run-up to full speed
};
CutterDrive MakeCutterDrive(double velocity_cm_s, double acceleration_m_s2);

// Where the cutter waits, centre x. The stream leaves the flap's face about one particle
// radius upstream of its lower edge and the largest particles bounce back off the flap by
// about as much again, so it keeps 1.5 largest diameters and 20 mm clear of the edge, plus
// its run-up and `park_offset_m` (a second attempt after the pilot found the stream
// further upstream).
double CutterParkX(double flap_edge_x, double d_max, double reach, const CutterDrive& drive,
                   double park_offset_m);

// The strokes once planned: the cutter's shuttle motion and, per stroke, the window during
// which its aperture is over the stream (the lot's windows).
struct StrokePlan {
  Motion motion;
  std::vector<std::pair<double, double>> windows;  // (from, to), s
  double stop_time = 0.0;                          // the last stroke's stop, s
  // When stroke `k` (1-based) comes to rest; the next starts kReversalDwell later.
  double StrokeStop(int k) const {
    return motion.start_time + k * (motion.LegDuration() + motion.dwell) - motion.dwell;
  }
};

// The stream where the pilot found it at the lip plane, and the cutter there.
struct StrokeSetting {
  double stream_x_min = 0.0, stream_x_max = 0.0;
  double x_park = 0.0, reach = 0.0, half_aperture = 0.0;
  int cuts = 1;
};
// Plans `cuts` strokes starting at `now`. A stream upstream of where the cutter could be
// at full speed fails with FailedPrecondition and sets `*park_shortfall_m` to how much
// further upstream it would have to park.
absl::StatusOr<StrokePlan> PlanStrokes(double now, const StrokeSetting& setting,
                                       const CutterDrive& drive, double flap_distance_m,
                                       double* park_shortfall_m);

// The cutter's position along x over the run: parked until the strokes are planned.
class CutterTrack {
 public:
  explicit CutterTrack(double x_park) : x_park_(x_park) {}
  void Start(StrokePlan plan) {
    plan_ = std::move(plan);
    started_ = true;
  }
  bool started() const { return started_; }
  double x_park() const { return x_park_; }
  double X(double t) const { return x_park_ + (started_ ? plan_.motion.Progress(t) : 0.0); }
  const StrokePlan& plan() const { return plan_; }
  // Whether the aperture is over the stream at `t` (in one of the lot's windows).
  bool InWindow(double t) const {
    for (const auto& [from, to] : plan_.windows)
      if (t >= from && t <= to) return true;
    return false;
  }
  // The stroke (0-based) an event at `t` belongs to: the one whose window holds it or is
  // nearest (strokes are a reversal apart, their windows far shorter); 0 before the plan.
  int StrokeAt(double t) const;
  // Ends the plan after its first `strokes` strokes (the sampler's motion must be ended to
  // match: Simulation::EndShuttleAfterPass).
  void EndAfterStroke(int strokes);

 private:
  double x_park_;
  bool started_ = false;
  StrokePlan plan_;
};

}  // namespace dem::scenario
