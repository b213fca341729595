#include "dem/scenarios/cutter_feed.h"

namespace dem::scenario {

CutterFeed::CutterFeed(const CutterParams& p, const CutterPlant& plant, double feed_kg_s,
                       double d_max)
    : feeder_(p.ore.groups, p.ore.density),
      rng_(p.seed),
      batch_mass_kg_(feed_kg_s * plant.batch_dt),
      belt_speed_m_s_(p.belt_speed_m_s),
      bed_min_(-plant.belt_length + 0.01, -plant.half_width, plant.belt_z + 0.001),
      bed_max_(bed_min_ + Vec3(plant.batch_length, plant.width, plant.batch_height)),
      bed_x_limit_(-plant.belt_length + 0.01 + plant.batch_length + d_max),
      bed_height_(plant.batch_height) {
  feeder_.RandomisePhase(rng_);
  const std::vector<SizeGroup>& groups = p.ore.groups;
  for (size_t g = 0; g < groups.size(); ++g) {
    radius_.push_back(groups[g].diameter_mm * 1e-3 / 2.0);
    particle_mass_.push_back(feeder_.ParticleMass(static_cast<int>(g)));
  }
}

CutterFeed::Batch CutterFeed::Next(const std::vector<std::pair<Vec3, double>>& obstacles) {
  std::vector<uint8_t> groups = feeder_.Next(batch_mass_kg_);
  std::vector<double> radii;
  for (uint8_t g : groups) radii.push_back(radius_[g]);
  Placement placed = PlaceSpheres(radii, bed_min_, bed_max_, obstacles, rng_);
  if (placed.placed.size() != groups.size()) {
    // Never silently feed less: a bed too dense to place is raised until it fits.
    Placement taller = PlaceSpheres(radii, bed_min_, bed_max_ + Vec3(0, 0, 2 * bed_height_),
                                    obstacles, rng_, 1000);
    placed = std::move(taller);
  }
  Batch batch;
  for (size_t k = 0; k < placed.placed.size(); ++k) {
    ParticleInit init;
    init.position = placed.positions[k];
    init.velocity = Vec3(belt_speed_m_s_, 0, 0);
    init.size_group = groups[placed.placed[k]];
    init.radius = radius_[init.size_group];
    init.material = kOre;
    batch.particles.push_back(init);
  }
  batch.unplaced = groups.size() - placed.placed.size();
  return batch;
}

std::vector<std::pair<Vec3, double>> CutterFeed::InTheBed(const ParticleStore& ps) const {
  std::vector<std::pair<Vec3, double>> obstacles;
  for (size_t k = 0; k < ps.size(); ++k) {
    if (ps.position[k].x() < bed_x_limit_) obstacles.push_back({ps.position[k], ps.radius[k]});
  }
  return obstacles;
}

}  // namespace dem::scenario
