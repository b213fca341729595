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

inline double SphereMass(double radius, double density) {
  return density * 4.0 / 3.0 * kPi * radius * radius * radius;
}

}  // namespace dem
