#include "dem/scenarios/cutter_stroke.h"

#include <limits>

#include "absl/strings/str_format.h"

namespace dem::scenario {

CutterDrive MakeCutterDrive(double velocity_cm_s, double acceleration_m_s2) {
  CutterDrive drive;
  drive.speed = velocity_cm_s / 100.0;
  drive.acceleration = acceleration_m_s2;
  drive.accel_distance = drive.speed * drive.speed / (2.0 * acceleration_m_s2);
  return drive;
}

double CutterParkX(double flap_edge_x, double d_max, double reach, const CutterDrive& drive,
                   double park_offset_m) {
  return flap_edge_x - 0.02 - 1.5 * d_max - reach - drive.accel_distance - kStreamClearance -
         park_offset_m;
}

namespace {

// Translation that reaches `speed` after accelerating over speed^2 / (2 a), cruises, and
// stops after `distance`.
Motion CutterMotion(double start, double speed, double accel, double distance) {
  Motion m;
  m.kind = Motion::Kind::kTranslation;
  m.direction = Vec3::UnitX();
  m.start_time = start;
  m.speed = speed;
  m.acceleration = accel;
  m.deceleration = accel;
  m.distance = distance;
  return m;
}

}  // namespace

absl::StatusOr<StrokePlan> PlanStrokes(double now, const StrokeSetting& s, const CutterDrive& drive,
                                       double flap_distance_m, double* park_shortfall_m) {
  const double speed = drive.speed, accel_distance = drive.accel_distance;
  // Cruise from the leading lip's outer edge reaching the stream to the trailing
  // lip's outer edge leaving it; accelerate and decelerate outside.
  const double cruise_from = s.stream_x_min - kStreamClearance - s.reach;  // cutter centre
  const double cruise_to = s.stream_x_max + kStreamClearance + s.reach;
  const double approach = cruise_from - s.x_park;
  if (approach < accel_distance) {
    *park_shortfall_m = accel_distance - approach;
    return absl::FailedPreconditionError(absl::StrFormat(
        "the stream reaches x=%g m, upstream of where the cutter could be at full speed "
        "(x=%g m); move the flap (flap_distance_m=%g) downstream",
        s.stream_x_min, s.x_park + accel_distance + s.reach + kStreamClearance, flap_distance_m));
  }
  const double total = cruise_to - s.x_park + accel_distance;
  // Start now: the cutter reaches cruise_from at full speed without waiting long.
  StrokePlan plan;
  plan.motion = CutterMotion(now, speed, drive.acceleration, total);
  plan.motion.passes = s.cuts;
  plan.motion.dwell = kReversalDwell;
  const double stroke_period = plan.motion.LegDuration() + kReversalDwell;
  const double x_cruise_forth = s.x_park + accel_distance;  // full speed reached, stroke 1
  const double x_cruise_back = s.x_park + total - accel_distance;
  // The aperture (not the lips) over the stream; strokes alternate forth and back.
  const double leading = s.stream_x_min - s.half_aperture;
  const double trailing = s.stream_x_max + s.half_aperture;
  for (int k = 0; k < s.cuts; ++k) {
    const double t_cruise = now + k * stroke_period + speed / drive.acceleration;
    if (k % 2 == 0) {
      plan.windows.push_back({t_cruise + (leading - x_cruise_forth) / speed,
                              t_cruise + (trailing - x_cruise_forth) / speed});
    } else {
      plan.windows.push_back({t_cruise + (x_cruise_back - trailing) / speed,
                              t_cruise + (x_cruise_back - leading) / speed});
    }
  }
  plan.stop_time = now + s.cuts * stroke_period - kReversalDwell;
  return plan;
}

int CutterTrack::StrokeAt(double t) const {
  int nearest = 0;
  double best = std::numeric_limits<double>::infinity();
  for (size_t k = 0; k < plan_.windows.size(); ++k) {
    const auto [from, to] = plan_.windows[k];
    const double distance = t < from ? from - t : (t > to ? t - to : 0.0);
    if (distance < best) {
      best = distance;
      nearest = static_cast<int>(k);
    }
  }
  return nearest;
}

void CutterTrack::EndAfterStroke(int strokes) {
  if (strokes < 1 || static_cast<size_t>(strokes) >= plan_.windows.size()) return;
  plan_.windows.resize(strokes);
  plan_.stop_time = plan_.StrokeStop(strokes);
  plan_.motion.passes = strokes;
}

}  // namespace dem::scenario
