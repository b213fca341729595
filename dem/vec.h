#pragma once
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>

namespace dem {

using Vec3 = Eigen::Vector3d;

// Standard gravity: the reference "weight" of the adhesion laws (f = 1 is a
// particle's weight) whatever gravity the scene uses.
inline constexpr double kStandardGravity = 9.81;
inline constexpr double kPi = 3.14159265358979323846;

// a x b, component by component, rounding as Eigen's cross does. g++ 12 may build Eigen's
// cross of a temporary in a stack slot with 8-byte stores and read it back with a 16-byte
// load, a store-to-load forwarding that fails and stalls the loop (docs/performance.md,
// "Store-to-load forwarding"); written out, the components stay in registers.
inline Vec3 Cross(const Vec3& a, const Vec3& b) {
  Vec3 c;
  c.x() = a.y() * b.z() - a.z() * b.y();
  c.y() = a.z() * b.x() - a.x() * b.z();
  c.z() = a.x() * b.y() - a.y() * b.x();
  return c;
}

inline double SphereMass(double radius, double density) {
  return density * 4.0 / 3.0 * kPi * radius * radius * radius;
}

}  // namespace dem
