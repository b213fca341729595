#include "dem/particles.h"

#include <algorithm>
#include <cstdint>

namespace dem {

void ParticleStore::Add(const ParticleInit& init, double density, uint32_t persistent_id) {
  const double m = SphereMass(init.radius, density);
  const double inertia_value = 0.4 * m * init.radius * init.radius;
  position.push_back(init.position);
  velocity.push_back(init.velocity);
  angular_velocity.push_back(init.rotation_locked ? Vec3::Zero() : init.angular_velocity);
  force.push_back(Vec3::Zero());
  torque.push_back(Vec3::Zero());
  external_force.push_back(Vec3::Zero());
  radius.push_back(init.radius);
  mass.push_back(m);
  inv_mass.push_back(1.0 / m);
  inertia.push_back(inertia_value);
  inv_inertia.push_back(init.rotation_locked ? 0.0 : 1.0 / inertia_value);
  material.push_back(init.material);
  size_group.push_back(init.size_group);
  id.push_back(persistent_id);
}

namespace {
template <typename T>
void Gather(std::vector<T>& values, const std::vector<uint32_t>& new_to_old) {
  std::vector<T> out(new_to_old.size());
  for (size_t k = 0; k < new_to_old.size(); ++k) out[k] = values[new_to_old[k]];
  values.swap(out);
}
}  // namespace

void ParticleStore::Permute(const std::vector<uint32_t>& new_to_old) {
  Gather(position, new_to_old);
  Gather(velocity, new_to_old);
  Gather(angular_velocity, new_to_old);
  Gather(force, new_to_old);
  Gather(torque, new_to_old);
  Gather(external_force, new_to_old);
  Gather(radius, new_to_old);
  Gather(mass, new_to_old);
  Gather(inv_mass, new_to_old);
  Gather(inertia, new_to_old);
  Gather(inv_inertia, new_to_old);
  Gather(material, new_to_old);
  Gather(size_group, new_to_old);
  Gather(id, new_to_old);
}

std::vector<uint32_t> ParticleStore::IndexOfId() const {
  uint32_t largest = 0;
  for (uint32_t v : id) largest = std::max(largest, v);
  std::vector<uint32_t> index(id.empty() ? 0 : largest + 1, UINT32_MAX);
  for (size_t k = 0; k < id.size(); ++k) index[id[k]] = static_cast<uint32_t>(k);
  return index;
}

}  // namespace dem
