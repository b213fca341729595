#include "dem/scenarios/cutter_mouth.h"

#include <cmath>

#include "dem/vec.h"

namespace dem::scenario {

void CutterMouth::Predict(uint32_t id, uint8_t group, const Vec3& x, const Vec3& v, double radius,
                          double t, const CutterTrack& track) {
  const double g_half = 0.5 * kStandardGravity;
  // z + vz tau - g tau^2 / 2 = 0, the root ahead (vz <= 0 while falling through).
  const double tau = (v.z() + std::sqrt(v.z() * v.z() + 4.0 * g_half * x.z())) / (2.0 * g_half);
  const double offset = x.x() + v.x() * tau - track.X(t + tau);
  const double y_at_lips = x.y() + v.y() * tau;
  MouthCounts& c = counts_[group];
  if (std::abs(offset) < half_aperture_ && std::abs(y_at_lips) < half_length_) {
    // Counted as turned away until it passes between the lips.
    ++c.ballistic;
    if (std::abs(offset) > half_aperture_ - radius) {
      prediction_[id] = MouthPrediction::kInsideEdgeBand;
      ++c.turned_away_at_edges;
    } else {
      prediction_[id] = MouthPrediction::kInsideClear;
      ++c.turned_away_in_clear;
    }
  } else {
    prediction_[id] = MouthPrediction::kOutside;
  }
}

void CutterMouth::Delimit(uint32_t id, uint8_t group) {
  delimited_[id] = 1;
  MouthCounts& c = counts_[group];
  ++c.delimited;
  switch (prediction_[id]) {
    case MouthPrediction::kInsideEdgeBand:
      --c.turned_away_at_edges;
      break;
    case MouthPrediction::kInsideClear:
      --c.turned_away_in_clear;
      break;
    case MouthPrediction::kOutside:
    case MouthPrediction::kNone:  // fed below the mouth plane: not predicted
      ++c.gained;
      break;
  }
}

}  // namespace dem::scenario
