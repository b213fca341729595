// hysteretic_linear, the Walton & Braun (1986) hysteretic spring, computed on one block
// against the paper's law worked by hand: per body K = E L (L its diameter; a wall uses the
// particle's diameter and the wall's E), Knl = m_s K1 K2/(K1+K2), Knu = Knl/e^2,
// F = max(min(F_prev + Knu (s - s_prev), Knl s), 0); the recoverable energy is F^2/(2 Knu).
#include <gtest/gtest.h>

#include <cmath>

#include "tests/dem/effects/effect_block.h"

namespace dem {
namespace {

using namespace effect_test;

constexpr double kRho = 2830.0;

struct Hysteretic {
  const EffectEntry& entry = Entry("hysteretic_linear");
  std::unique_ptr<NormalEffect> law;
  Hysteretic() {
    const EffectInfo& info = entry.info;
    std::vector<ParamValues> v(4);
    v[kOreOre] = Values(info, {{"restitution", 0.3}});  // stiffness_multiplier: default
    v[kOreSteel] = v[kSteelOre] = Values(info, {{"restitution", 0.5}, {"stiffness_multiplier", 0.1}});
    v[kSteelSteel] = Values(info, {{"restitution", 0.9}, {"stiffness_multiplier", 1.0}});
    law = entry.factory.make_normal(TwoMaterials(), v);
  }
};

TEST(HystereticLinear, LoadsAtTheSeriesStiffnessOfBothBodiesOnTheFirstContact) {
  Hysteretic h;
  ASSERT_EQ(h.entry.info.params[h.entry.info.ParamIndex("stiffness_multiplier")].default_value, 1.0);
  Block blk;
  // Ore 5 mm on ore 2.5 mm, 10 um overlap: K1 = 1e7 * 0.010 = 1e5, K2 = 1e7 * 0.005 = 5e4 N/m.
  const int pair = blk.AddPair(kOreOre, 5e-3, 2.5e-3, kRho, 1e-5, Vec3(0, 0, 1));
  // Ore 4 mm on a steel wall, 2 um: K1 = 1e7 * 0.008 = 8e4, K2 = 2e11 * 0.008 = 1.6e9, m_s 0.1.
  const int wall = blk.AddWall(kOreSteel, 4e-3, kRho, 2e-6, Vec3(0, 1, 0));
  // Ore pair 1 um apart with a stale record: no force, record cleared.
  const int gap = blk.AddPair(kOreOre, 5e-3, 2.5e-3, kRho, -1e-6, Vec3(1, 0, 0));
  blk.history[gap][0] = 5.0;
  blk.history[gap][1] = 3e-6;
  // Steel 3 mm on steel 3 mm, 1 um: K1 = K2 = 2e11 * 0.006 = 1.2e9, Knl = 6e8 N/m.
  const int steel = blk.AddPair(kSteelSteel, 3e-3, 3e-3, kRho, 1e-6, Vec3(0, 0, -1));
  h.law->Compute(blk.b);

  const double knl_pair = 1e5 * 5e4 / (1e5 + 5e4);                 // 33333.3 N/m
  const double knl_wall = 0.1 * (8e4 * 1.6e9) / (8e4 + 1.6e9);      // 7999.6 N/m
  const double knl_steel = 6e8;
  const double knu_pair = knl_pair / (0.3 * 0.3), knu_wall = knl_wall / (0.5 * 0.5);
  const double knu_steel = knl_steel / (0.9 * 0.9);
  // First loading from F_prev = 0, s_prev = 0: min(Knu s, Knl s) = Knl s.
  const double f_pair = knl_pair * 1e-5, f_wall = knl_wall * 2e-6, f_steel = knl_steel * 1e-6;

  EXPECT_TRUE(Near(blk.b.normal_stiffness[pair], knl_pair, kRel));
  EXPECT_TRUE(Near(blk.b.normal_stiffness[wall], knl_wall, kRel));
  EXPECT_TRUE(Near(blk.b.normal_stiffness[gap], knl_pair, kRel));  // the loading stiffness even apart
  EXPECT_TRUE(Near(blk.b.normal_stiffness[steel], knl_steel, kRel));
  for (int k : {pair, wall, gap, steel}) EXPECT_EQ(blk.b.normal_damping[k], 0.0) << k;

  EXPECT_TRUE(Near(blk.b.normal_force[pair], f_pair, kRel));
  EXPECT_TRUE(Near(blk.b.normal_force[wall], f_wall, kRel));
  EXPECT_EQ(blk.b.normal_force[gap], 0.0);
  EXPECT_TRUE(Near(blk.b.normal_force[steel], f_steel, kRel));

  EXPECT_TRUE(Near(blk.b.elastic_energy[pair], 0.5 * f_pair * f_pair / knu_pair, kRel));
  EXPECT_TRUE(Near(blk.b.elastic_energy[wall], 0.5 * f_wall * f_wall / knu_wall, kRel));
  EXPECT_EQ(blk.b.elastic_energy[gap], 0.0);
  EXPECT_TRUE(Near(blk.b.elastic_energy[steel], 0.5 * f_steel * f_steel / knu_steel, kRel));

  // History: [0] the force just returned, [1] the overlap it was returned at.
  EXPECT_TRUE(Near(blk.history[pair][0], f_pair, kRel));
  EXPECT_EQ(blk.history[pair][1], 1e-5);
  EXPECT_TRUE(Near(blk.history[wall][0], f_wall, kRel));
  EXPECT_EQ(blk.history[wall][1], 2e-6);
  EXPECT_EQ(blk.history[gap][0], 0.0);
  EXPECT_EQ(blk.history[gap][1], 0.0);
  EXPECT_TRUE(Near(blk.history[steel][0], f_steel, kRel));
  EXPECT_EQ(blk.history[steel][1], 1e-6);
}

// One pair and one wall contact driven through a loading-unloading cycle, a call per overlap.
// The pair (e = 0.3, Knu = Knl/0.09) loads to 20 um on Knl, unloads on Knu, reloads on Knu
// below the loading line, parts at a plastic overlap F/Knu short of the peak, reloads from
// that overlap on Knu, and parts; the wall (e = 0.5, Knu = 4 Knl) follows the same overlaps.
TEST(HystereticLinear, LeavesTheEnergyUnwrittenWhenTheBlockDoesNotAskForIt) {
  Hysteretic h;
  Block blk;
  blk.b.compute_energy = false;  // the simulation's default: no energy tracked
  const int pair = blk.AddPair(kOreOre, 5e-3, 2.5e-3, kRho, 1e-5, Vec3(0, 0, 1));
  h.law->Compute(blk.b);
  EXPECT_TRUE(Near(blk.b.normal_force[pair], 1e5 * 5e4 / (1e5 + 5e4) * 1e-5, kRel));
  EXPECT_EQ(blk.b.elastic_energy[pair], Block::kPoison);
}

TEST(HystereticLinear, UnloadsAndReloadsOnKnlOverESquaredBelowTheLoadingLine) {
  Hysteretic h;
  Block blk;
  const int pair = blk.AddPair(kOreOre, 5e-3, 2.5e-3, kRho, 0.0, Vec3(0, 0, 1));
  const int wall = blk.AddWall(kOreSteel, 4e-3, kRho, 0.0, Vec3(0, 1, 0));
  const double knl_p = 1e5 * 5e4 / (1e5 + 5e4), knu_p = knl_p / 0.09;
  const double knl_w = 0.1 * (8e4 * 1.6e9) / (8e4 + 1.6e9), knu_w = knl_w / 0.25;

  struct Step {
    double s;
    double pair_force, wall_force;
  };
  // Worked step by step from F = max(min(F_prev + Knu (s - s_prev), Knl s), 0).
  const double p3 = knl_p * 2e-5 - knu_p * 1e-6;   // unloading from the peak
  const double p4 = p3 + knu_p * 0.5e-6;           // reloading: p4 = Knl 1.44e-5 < Knl 1.95e-5
  const double w3 = knl_w * 2e-5 - knu_w * 1e-6;   // = Knl 1.6e-5
  const double w4 = w3 + knu_w * 0.5e-6;           // = Knl 1.8e-5 < Knl 1.95e-5
  const double w5 = w4 - knu_w * 0.45e-5;          // = Knl 0: parts exactly at 15 um
  const Step steps[] = {
      {1e-5, knl_p * 1e-5, knl_w * 1e-5},
      {2e-5, knl_p * 2e-5, knl_w * 2e-5},          // Knu ds > Knl ds: the loading line caps
      {1.9e-5, p3, w3},
      {1.95e-5, p4, w4},
      {1.5e-5, 0.0, std::max(w5, 0.0)},            // pair: p4 - Knu 4.5e-6 < 0, clamped
      {1.6e-5, knu_p * 1e-6, std::max(w5, 0.0) + knu_w * 1e-6},  // from F = 0 at 15 um
      {-1e-7, 0.0, 0.0},
  };
  ASSERT_GT(p3, 0.0);
  ASSERT_LT(p4, knl_p * 1.95e-5);
  ASSERT_LT(p4 - knu_p * 0.45e-5, 0.0);
  int n = 0;
  for (const Step& st : steps) {
    ++n;
    blk.b.overlap[pair] = blk.b.overlap[wall] = st.s;
    h.law->Compute(blk.b);
    // w5 is 0 up to round-off: compare the wall at an absolute 1e-12 of its peak force.
    EXPECT_TRUE(Near(blk.b.normal_force[pair], st.pair_force, kRel)) << "step " << n;
    EXPECT_NEAR(blk.b.normal_force[wall], st.wall_force, 1e-12 * knl_w * 2e-5) << "step " << n;
    EXPECT_TRUE(Near(blk.b.elastic_energy[pair], 0.5 * st.pair_force * st.pair_force / knu_p, kRel))
        << "step " << n;
    EXPECT_NEAR(blk.b.elastic_energy[wall], 0.5 * st.wall_force * st.wall_force / knu_w,
                1e-12 * 0.5 * knl_w * 2e-5 * knl_w * 2e-5 / knu_w)
        << "step " << n;
    EXPECT_TRUE(Near(blk.history[pair][0], st.pair_force, kRel)) << "step " << n;
    EXPECT_EQ(blk.history[pair][1], st.s > 0.0 ? st.s : 0.0) << "step " << n;
    EXPECT_TRUE(Near(blk.b.normal_stiffness[pair], knl_p, kRel)) << "step " << n;
    EXPECT_TRUE(Near(blk.b.normal_stiffness[wall], knl_w, kRel)) << "step " << n;
  }
}

// Time scales of a binary impact: loading for a quarter period (pi/2) sqrt(m*/Knl), unloading
// on Knu = Knl/e^2 for (pi/2) sqrt(m*/Knu) = e (pi/2) sqrt(m*/Knl); the shortest stage to
// resolve is the unloading one, the contact lasts (1 + e) (pi/2) sqrt(m*/Knl).
TEST(HystereticLinear, ResolvesTheUnloadingQuarterPeriodAndLastsOnePlusETimesTheLoadingOne) {
  Hysteretic h;
  const double mi = Mass(5e-3, kRho), mj = Mass(2.5e-3, kRho);
  const NormalEffect::PairProbe pair{kOreOre, false, 5e-3, 2.5e-3, mi, mj};
  const double quarter_pair = 0.5 * kPi * std::sqrt((mi * mj / (mi + mj)) / (1e5 * 5e4 / 1.5e5));
  EXPECT_TRUE(Near(h.law->ResolvedTime(pair), 0.3 * quarter_pair, kRoot));
  EXPECT_TRUE(Near(h.law->ContactDuration(pair), 1.3 * quarter_pair, kRoot));
  // A wall probe: m* = mi, and the wall's spring takes the particle's diameter.
  const double mw = Mass(4e-3, kRho);
  const NormalEffect::PairProbe wall{kOreSteel, true, 4e-3, 0.0, mw, 0.0};
  const double quarter_wall = 0.5 * kPi * std::sqrt(mw / (0.1 * 8e4 * 1.6e9 / (8e4 + 1.6e9)));
  EXPECT_TRUE(Near(h.law->ResolvedTime(wall), 0.5 * quarter_wall, kRoot));
  EXPECT_TRUE(Near(h.law->ContactDuration(wall), 1.5 * quarter_wall, kRoot));
}

}  // namespace
}  // namespace dem
