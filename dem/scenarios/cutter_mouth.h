#pragma once
// The mouth's account (docs/cutter.md): which particles passed between the lips (Gy's
// delimited increment) and what decided it. A particle falling through a plane 2 d_max
// above the lips, high enough that nothing there has yet struck them or been thrown back
// by them (a rebound at restitution 0.3 rises well under 2 d_max), is projected in free
// fall to the lip plane and set against where the cutter will be then. Per group,
// delimited = ballistic - turned away (at the edges, in the clear) + gained, exactly.
#include <cmath>
#include <cstdint>
#include <vector>

#include "dem/scenarios/cutter_geometry.h"
#include "dem/scenarios/cutter_stroke.h"
#include "dem/scenarios/cutter_tally.h"

namespace dem::scenario {

// Where a particle was heading, judged in free fall from the mouth plane: outside the
// aperture, inside it clear of the edges, or inside within one radius of an edge (a
// sphere there strikes the edge on its way in).
enum class MouthPrediction : uint8_t { kNone, kOutside, kInsideClear, kInsideEdgeBand };

class CutterMouth {
 public:
  CutterMouth(const CutterShape& shape, double d_max, size_t groups)
      : half_aperture_(shape.half_aperture),
        half_length_(shape.half_length),
        plane_z_(2.0 * d_max),
        groups_(groups) {}

  // A particle fed in (ids are consecutive from 0), not yet predicted.
  void Add() {
    prediction_.push_back(MouthPrediction::kNone);
    delimited_.push_back(0);
    stroke_.push_back(-1);
  }
  // A particle's move from height `last_z` to `x` at time `t`: predicted once, when it
  // first falls through the mouth plane.
  void Watch(uint32_t id, uint8_t group, float last_z, const Vec3& x, const Vec3& v, double radius,
             double t, const CutterTrack& track) {
    if (prediction_[id] == MouthPrediction::kNone && last_z > plane_z_ && x.z() <= plane_z_)
      Predict(id, group, x, v, radius, t, track);
  }
  // Down through the lip plane at `x` at time `t`, with the cutter at `cutter_x`: delimited
  // the first time it passes between the lips. Any passage counts: a particle that first
  // crossed on a lip face and bounced back over the slot is taken through it all the same.
  void Pass(uint32_t id, uint8_t group, const Vec3& x, double cutter_x, double t,
            const CutterTrack& track) {
    if (!delimited_[id] && std::abs(x.x() - cutter_x) < half_aperture_ &&
        std::abs(x.y()) < half_length_)
      Delimit(id, group, track.StrokeAt(t));
  }
  bool delimited(uint32_t id) const { return delimited_[id] != 0; }
  // The stroke (0-based) the particle headed into or, if it was not heading in, passed in;
  // -1 for one neither predicted in nor delimited.
  int stroke(uint32_t id) const { return stroke_[id]; }
  // Summed over the strokes, and for one stroke (zero counts for a stroke with none).
  MouthCounts counts(size_t group) const;
  MouthCounts stroke_counts(size_t stroke, size_t group) const {
    return stroke < by_stroke_.size() ? by_stroke_[stroke][group] : MouthCounts{};
  }
  size_t strokes_counted() const { return by_stroke_.size(); }
  // Moves what was counted in stroke `strokes` or later into the last kept one (the plan
  // ended after `strokes` strokes; a stray event past it belongs to the last).
  void FoldStrokesFrom(size_t strokes);

 private:
  void Predict(uint32_t id, uint8_t group, const Vec3& x, const Vec3& v, double radius, double t,
               const CutterTrack& track);
  void Delimit(uint32_t id, uint8_t group, int stroke_now);
  MouthCounts& At(int stroke, uint8_t group);

  double half_aperture_, half_length_, plane_z_;
  size_t groups_;
  std::vector<MouthPrediction> prediction_;       // by id
  std::vector<uint8_t> delimited_;                // by id
  std::vector<int16_t> stroke_;                   // by id
  std::vector<std::vector<MouthCounts>> by_stroke_;  // [stroke][group]
};

}  // namespace dem::scenario
