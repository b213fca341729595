#pragma once
// Helpers of the block tests of the physics catalogue: an effect's parameter values built by
// name from its schema, and contacts laid into one ContactBlock the way the simulation lays
// them (dem/simulation.cpp). Only dem/effects/effect.h's public interface is used.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <initializer_list>
#include <string>
#include <utility>
#include <vector>

#include "dem/effects/effect.h"

namespace dem::effect_test {

// The effect's catalogue entry; fails the test when the name is not catalogued.
inline const EffectEntry& Entry(const std::string& name) {
  const EffectEntry* entry = FindEffect(name);
  EXPECT_NE(entry, nullptr) << name << " is not in the catalogue";
  static const EffectEntry kNone;
  return entry != nullptr ? *entry : kNone;
}

// One pair type's values: the schema's defaults, `given` set by name, and a parameter that
// follows another (mu_d follows mu_s) takes that one's value when it is not given itself.
inline ParamValues Values(const EffectInfo& info,
                          std::initializer_list<std::pair<std::string, double>> given) {
  ParamValues v(info.params.size());
  for (size_t k = 0; k < info.params.size(); ++k) v[k] = info.params[k].default_value;
  std::vector<bool> set(info.params.size(), false);
  for (const auto& [name, value] : given) {
    const int k = info.ParamIndex(name);
    EXPECT_GE(k, 0) << info.name << " has no parameter " << name;
    if (k < 0) continue;
    v[k] = value;
    set[k] = true;
  }
  for (size_t k = 0; k < info.params.size(); ++k) {
    if (info.params[k].follows.empty() || set[k]) continue;
    const int leader = info.ParamIndex(info.params[k].follows);
    if (leader >= 0) v[k] = v[leader];
  }
  return v;
}

// Two materials: 0 an ore (E 1e7 Pa, nu 0.3), 1 a steel (E 2e11 Pa, nu 0.25). Pair types
// a * 2 + b: 0 ore-ore, 1 ore-steel (an ore particle on a steel wall), 2 steel-ore,
// 3 steel-steel.
inline constexpr double kOreE = 1e7, kOreNu = 0.3, kSteelE = 2e11, kSteelNu = 0.25;
inline constexpr int kOreOre = 0, kOreSteel = 1, kSteelOre = 2, kSteelSteel = 3;

inline BindContext TwoMaterials() {
  BindContext ctx;
  ctx.material_count = 2;
  ctx.youngs_modulus = {kOreE, kSteelE};
  ctx.poisson_ratio = {kOreNu, kSteelNu};
  ctx.smallest_radius = 2e-3;
  ctx.largest_radius = 6e-3;
  ctx.gravity = 9.81;
  return ctx;
}

// A sphere's mass and moment of inertia.
inline double Mass(double radius, double density) {
  return density * 4.0 / 3.0 * kPi * radius * radius * radius;
}
inline double Inertia(double radius, double density) {
  return 0.4 * Mass(radius, density) * radius * radius;
}

inline constexpr int kHistoryDoubles = 8;  // more than any effect keeps

// One block and the history records of its contacts.
struct Block {
  // Energies on, as when the simulation tracks them (the laws skip them otherwise).
  Block() { b.compute_energy = true; }
  ContactBlock b{};
  std::array<std::array<double, kHistoryDoubles>, kBlockCapacity> history{};

  // Kinematics common to pairs and walls; outputs poisoned so that an unwritten one shows.
  int Add(int pair_type, bool wall, double overlap, const Vec3& normal) {
    const int k = b.count++;
    b.pair_type[k] = static_cast<uint16_t>(pair_type);
    b.is_wall[k] = wall;
    b.overlap[k] = overlap;
    b.normal[k] = normal.normalized();
    b.normal_velocity[k] = 0.0;
    b.tangential_velocity[k].setZero();
    b.rolling_velocity[k].setZero();
    b.history[k] = history[k].data();
    b.normal_stiffness[k] = b.normal_damping[k] = b.normal_force[k] = kPoison;
    b.adhesion_force[k] = 0.0;  // the composite zeroes it; adhesion effects add to it
    b.friction_load[k] = 0.0;
    b.tangential_force[k] = Vec3::Constant(kPoison);
    b.rolling_torque[k] = Vec3::Constant(kPoison);
    b.elastic_energy[k] = kPoison;
    return k;
  }
  // Particle pair of radii ri, rj and density rho (m* and I* follow), as the simulation fills
  // it: R* = Ri Rj/(Ri+Rj), m* = mi mj/(mi+mj), I* = Ii Ij/(Ii+Ij), levers R - s/2.
  int AddPair(int pair_type, double ri, double rj, double rho, double overlap, const Vec3& n) {
    return AddPairOf(pair_type, ri, rho, rj, rho, overlap, n);
  }
  // The same with a density per sphere.
  int AddPairOf(int pair_type, double ri, double rho_i, double rj, double rho_j, double overlap,
                const Vec3& n) {
    const int k = Add(pair_type, false, overlap, n);
    const double mi = Mass(ri, rho_i), mj = Mass(rj, rho_j);
    const double ii = Inertia(ri, rho_i), ij = Inertia(rj, rho_j);
    b.radius_i[k] = ri;
    b.radius_j[k] = rj;
    b.mass_i[k] = mi;
    b.mass_j[k] = mj;
    b.reduced_radius[k] = ri * rj / (ri + rj);
    b.reduced_mass[k] = mi * mj / (mi + mj);
    b.reduced_inertia[k] = ii * ij / (ii + ij);
    b.lever_i[k] = ri - 0.5 * overlap;
    b.lever_j[k] = rj - 0.5 * overlap;
    return k;
  }
  // Particle of radius r on a wall: radius_j = r, mass_j = 0, R* = r, m* = m, I* = I.
  int AddWall(int pair_type, double r, double rho, double overlap, const Vec3& n) {
    const int k = Add(pair_type, true, overlap, n);
    b.radius_i[k] = b.radius_j[k] = r;
    b.mass_i[k] = Mass(r, rho);
    b.mass_j[k] = 0.0;
    b.reduced_radius[k] = r;
    b.reduced_mass[k] = Mass(r, rho);
    b.reduced_inertia[k] = Inertia(r, rho);
    b.lever_i[k] = r - 0.5 * overlap;
    b.lever_j[k] = 0.0;
    return k;
  }

  static constexpr double kPoison = -123456.0;
};

// |actual - expected| <= rel |expected| (an expected 0 must be exactly 0).
inline ::testing::AssertionResult Near(double actual, double expected, double rel) {
  if (std::abs(actual - expected) <= rel * std::abs(expected)) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure()
         << "actual " << actual << " expected " << expected << " (relative error "
         << (expected != 0.0 ? (actual - expected) / expected : actual) << ", allowed " << rel << ")";
}
inline ::testing::AssertionResult Near(const Vec3& actual, const Vec3& expected, double rel) {
  const double scale = expected.norm();
  if ((actual - expected).norm() <= rel * scale) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure()
         << "actual (" << actual.transpose() << ") expected (" << expected.transpose()
         << "), |difference| " << (actual - expected).norm() << ", allowed " << rel * scale;
}

inline constexpr double kRel = 1e-12;   // plain arithmetic
inline constexpr double kRoot = 1e-10;  // chains of pow, sqrt, cbrt

}  // namespace dem::effect_test
