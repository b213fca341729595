#pragma once
#include <cstdint>
#include <vector>

#include "dem/vec.h"

namespace dem {

struct ParticleInit {
  Vec3 position = Vec3::Zero();
  Vec3 velocity = Vec3::Zero();
  Vec3 angular_velocity = Vec3::Zero();
  double radius = 0.0;
  uint16_t material = 0;
  uint8_t size_group = 0;
  bool rotation_locked = false;  // infinite moment of inertia (sliding-block tests)
};

// Structure-of-arrays particle storage. The storage order changes when the
// neighbour search re-sorts particles in space; `id` is the persistent name.
struct ParticleStore {
  std::vector<Vec3> position, velocity, angular_velocity, force, torque;
  std::vector<Vec3> external_force;  // constant applied load per particle (tests, pulls)
  std::vector<double> radius, mass, inv_mass, inertia, inv_inertia;
  std::vector<uint16_t> material;
  std::vector<uint8_t> size_group;
  std::vector<uint32_t> id;

  size_t size() const { return id.size(); }
  void Add(const ParticleInit& init, double density, uint32_t persistent_id);
  // Reorders (or, with fewer indices, compacts) every array: new index k holds old
  // index new_to_old[k].
  void Permute(const std::vector<uint32_t>& new_to_old);
  // Storage index of each persistent id (UINT32_MAX for ids no longer present).
  std::vector<uint32_t> IndexOfId() const;
};

}  // namespace dem
