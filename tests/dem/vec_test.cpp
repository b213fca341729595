// dem::Cross, the cross product written out for the kernel's hot loops: it must round
// exactly as Eigen's cross does, or the kernel's figures would move (docs/golden).
#include "dem/vec.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace dem {
namespace {

TEST(Cross, IsTheRightHandedProductOfTheUnitVectors) {
  EXPECT_EQ(Cross(Vec3::UnitX(), Vec3::UnitY()), Vec3::UnitZ());
  EXPECT_EQ(Cross(Vec3::UnitY(), Vec3::UnitZ()), Vec3::UnitX());
  EXPECT_EQ(Cross(Vec3::UnitZ(), Vec3::UnitX()), Vec3::UnitY());
  EXPECT_EQ(Cross(Vec3(1, 2, 3), Vec3(4, 5, 6)), Vec3(-3, 6, -3));  // by hand
}

TEST(Cross, RoundsBitForBitAsEigensCrossOnVectorsOfEveryScale) {
  std::mt19937_64 rng(20261225);
  std::uniform_real_distribution<double> mantissa(-1.0, 1.0);
  std::uniform_int_distribution<int> exponent(-30, 30);
  for (int k = 0; k < 10000; ++k) {
    Vec3 a, b;
    for (int d = 0; d < 3; ++d) {
      a[d] = std::ldexp(mantissa(rng), exponent(rng));
      b[d] = std::ldexp(mantissa(rng), exponent(rng));
    }
    const Vec3 ours = Cross(a, b), eigens = a.cross(b);
    for (int d = 0; d < 3; ++d)
      ASSERT_EQ(ours[d], eigens[d]) << "component " << d << " of case " << k;
  }
}

}  // namespace
}  // namespace dem
