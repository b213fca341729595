// rolling_viscous, the tutorial's second example effect (docs/loop-tutorial.md), on one
// block against the law worked by hand: M = -k R* F (R* w), limited to I* |w|/dt; none
// apart or without relative rotation. Then its analytic case and its place among a
// diagnosis's candidates.
#include <gtest/gtest.h>

#include <algorithm>

#include "client/loop/candidates.h"
#include "dem/effects/effect.h"
#include "dem/model_spec.h"
#include "tests/dem/effects/effect_block.h"

namespace dem {
namespace {

using namespace effect_test;

constexpr double kRho = 2830.0;

TEST(RollingViscous, OpposesTheRotationInProportionToTheRollingSpeedOrStopsItInOneStep) {
  const EffectEntry& entry = Entry("rolling_viscous");
  std::vector<ParamValues> v(4, Values(entry.info, {{"k", 0.8}}));
  v[kOreSteel] = v[kSteelOre] = Values(entry.info, {{"k", 2.0}});
  std::unique_ptr<ContactEffect> law = entry.factory.make_contact(TwoMaterials(), v);
  const double dt = 1e-5;
  Block blk;
  blk.b.dt = dt;
  // 1. Ore pair 5 mm on 2.5 mm, load 1 N, rolling at 50 rad/s.
  const int pair = blk.AddPair(kOreOre, 5e-3, 2.5e-3, kRho, 1e-6, Vec3(0, 0, 1));
  blk.b.friction_load[pair] = 1.0;
  blk.b.rolling_velocity[pair] = Vec3(30.0, -40.0, 0.0);
  // 2. Ore 4 mm on a steel wall, load 2 N, at 10 rad/s; 3. the same under 100 N, where the
  // viscous torque would reverse the rotation within the step.
  const int wall = blk.AddWall(kOreSteel, 4e-3, kRho, 1e-6, Vec3(1, 0, 0));
  blk.b.friction_load[wall] = 2.0;
  blk.b.rolling_velocity[wall] = Vec3(0.0, 10.0, 0.0);
  const int spun = blk.AddWall(kOreSteel, 4e-3, kRho, 1e-6, Vec3(1, 0, 0));
  blk.b.friction_load[spun] = 100.0;
  blk.b.rolling_velocity[spun] = Vec3(0.0, 10.0, 0.0);
  // 4. A pair 1 um apart; 5. one touching without relative rotation.
  const int gap = blk.AddPair(kOreOre, 5e-3, 2.5e-3, kRho, -1e-6, Vec3(0, 0, 1));
  blk.b.friction_load[gap] = 1.0;
  blk.b.rolling_velocity[gap] = Vec3(1.0, 0.0, 0.0);
  const int still = blk.AddPair(kOreOre, 5e-3, 2.5e-3, kRho, 1e-6, Vec3(0, 0, 1));
  blk.b.friction_load[still] = 1.0;
  law->Compute(blk.b);

  // 1. R* = 5 x 2.5 / 7.5 mm = 1.667 mm: M = 0.8 x R* x 1 N x R* x 50 rad/s along -w/|w|.
  const double r = 5e-3 * 2.5e-3 / 7.5e-3;
  EXPECT_TRUE(Near(blk.b.rolling_torque[pair], -0.8 * r * 1.0 * r * Vec3(30.0, -40.0, 0.0), kRel));
  // 2. R* = 4 mm: M = 2 x 4e-3 x 2 x 4e-3 x 10 = 6.4e-4 N m, below I w/dt.
  const double i_wall = 0.4 * Mass(4e-3, kRho) * 16e-6;
  ASSERT_LT(6.4e-4, i_wall * 10.0 / dt);
  EXPECT_TRUE(Near(blk.b.rolling_torque[wall], Vec3(0.0, -6.4e-4, 0.0), kRel));
  // 3. 0.032 N m would be more than I w / dt: the stopping torque.
  ASSERT_GT(0.032, i_wall * 10.0 / dt);
  EXPECT_TRUE(Near(blk.b.rolling_torque[spun], Vec3(0.0, -i_wall * 10.0 / dt, 0.0), kRel));
  EXPECT_EQ(blk.b.rolling_torque[gap], Vec3::Zero());
  EXPECT_EQ(blk.b.rolling_torque[still], Vec3::Zero());
}

TEST(RollingViscous, RollsASphereSevenV0OverFiveKgAsItsValidationCaseSays) {
  const EffectEntry& entry = Entry("rolling_viscous");
  ASSERT_NE(entry.validation.run, nullptr);
  for (const ValidationRecord& r : entry.validation.run()) {
    EXPECT_TRUE(r.pass) << r.name << ": measured " << r.measured << ", expected " << r.expected;
  }
}

TEST(RollingViscous, IsADiagnosisCandidateInTheRollingSlotOfAModelWithoutRolling) {
  absl::StatusOr<ModelSpec> bare = ParseModelSpec(
      "normal=hysteretic_linear(restitution=0.3) tangential=coulomb_spring(mu_s=0.6) body=gravity");
  ASSERT_TRUE(bare.ok()) << bare.status();
  const std::vector<crosscut::Candidate> candidates = crosscut::ListCandidates(*bare);
  const auto it = std::find_if(candidates.begin(), candidates.end(), [](const crosscut::Candidate& c) {
    return c.name == "rolling_viscous";
  });
  ASSERT_NE(it, candidates.end());
  EXPECT_EQ(it->parameter, "k");
  EXPECT_EQ(it->slot, Slot::kRolling);
}

}  // namespace
}  // namespace dem
