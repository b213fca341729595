#pragma once
// The cutter scenario's feed: every batch_dt, a batch with the stream's mass for that
// interval and the lot's size distribution is placed at random (seeded) in the bed on the
// belt's last stretch, moving at belt speed.
#include <random>
#include <utility>
#include <vector>

#include "dem/particles.h"
#include "dem/scenarios/cutter.h"
#include "dem/scenarios/cutter_geometry.h"

namespace dem::scenario {

class CutterFeed {
 public:
  // `p` as simulated (diameters scaled).
  CutterFeed(const CutterParams& p, const CutterPlant& plant, double feed_kg_s, double d_max);

  struct Batch {
    std::vector<ParticleInit> particles;
    size_t unplaced = 0;  // found no place even in a bed three times as deep
  };
  // The next batch, placed clear of `obstacles` (see InTheBed).
  Batch Next(const std::vector<std::pair<Vec3, double>>& obstacles);
  // The particles of `ps` still where the next batch goes, with their radii.
  std::vector<std::pair<Vec3, double>> InTheBed(const ParticleStore& ps) const;

  double particle_mass(size_t group) const { return particle_mass_[group]; }

 private:
  StratifiedFeed feeder_;
  std::mt19937_64 rng_;
  std::vector<double> radius_, particle_mass_;  // of one particle, by group
  double batch_mass_kg_, belt_speed_m_s_;
  Vec3 bed_min_, bed_max_;
  double bed_x_limit_;  // a particle upstream of this is in the way of the next batch
  double bed_height_;
};

}  // namespace dem::scenario
