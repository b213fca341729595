#include "dem/scenarios/cutter_mouth.h"

#include <algorithm>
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
  if (std::abs(offset) < half_aperture_ && std::abs(y_at_lips) < half_length_) {
    // Counted as turned away until it passes between the lips.
    stroke_[id] = static_cast<int16_t>(track.StrokeAt(t + tau));
    MouthCounts& c = At(stroke_[id], group);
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

void CutterMouth::Delimit(uint32_t id, uint8_t group, int stroke_now) {
  delimited_[id] = 1;
  // A ballistic particle stays with the stroke it headed into, so that each stroke's
  // delimited = ballistic - turned away + gained holds; a gained one joins the stroke now.
  if (stroke_[id] < 0) stroke_[id] = static_cast<int16_t>(stroke_now);
  MouthCounts& c = At(stroke_[id], group);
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

MouthCounts& CutterMouth::At(int stroke, uint8_t group) {
  const size_t k = static_cast<size_t>(std::max(stroke, 0));
  if (k >= by_stroke_.size()) by_stroke_.resize(k + 1, std::vector<MouthCounts>(groups_));
  return by_stroke_[k][group];
}

MouthCounts CutterMouth::counts(size_t group) const {
  MouthCounts sum;
  for (const std::vector<MouthCounts>& stroke : by_stroke_) sum += stroke[group];
  return sum;
}

void CutterMouth::FoldStrokesFrom(size_t strokes) {
  if (strokes == 0 || by_stroke_.size() <= strokes) return;
  for (size_t k = strokes; k < by_stroke_.size(); ++k) {
    for (size_t g = 0; g < groups_; ++g) by_stroke_[strokes - 1][g] += by_stroke_[k][g];
  }
  by_stroke_.resize(strokes);
  for (int16_t& s : stroke_)
    if (s >= static_cast<int16_t>(strokes)) s = static_cast<int16_t>(strokes - 1);
}

}  // namespace dem::scenario
