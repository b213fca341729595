// Every contact effect of the catalogue gives a contact the same bits whether it computes
// it in a full block of 64 (where a lane kernel, dem/effects/lanes.h, takes eight at a time)
// or alone (the scalar law). So an effect's fast kernel cannot drift from its physics, and a
// result does not depend on how contacts happen to fall into blocks.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <random>

#include "tests/dem/effects/effect_block.h"

namespace dem {
namespace {

using namespace effect_test;

// TwoMaterials with every declared material property at its default, as the binder fills it.
BindContext SceneFor(const EffectInfo& info) {
  BindContext ctx = TwoMaterials();
  ctx.material_properties.resize(ctx.material_count);
  for (auto& properties : ctx.material_properties)
    for (const MaterialProperty& p : info.material_properties) properties[p.name] = p.default_value;
  return ctx;
}

// A full block of contacts of every kind: pairs and walls, apart and touching, loading and
// unloading, sticking and sliding, with records and hand-offs drawn at random.
void FillRandomBlock(Block& blk, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  auto vec = [&](double scale) -> Vec3 {
    return Vec3(unit(rng) - 0.5, unit(rng) - 0.5, unit(rng) - 0.5) * scale;
  };
  for (int k = 0; k < kBlockCapacity; ++k) {
    const double ri = 1e-3 + 5e-3 * unit(rng), rj = 1e-3 + 5e-3 * unit(rng);
    const double overlap = unit(rng) < 0.25 ? -2e-5 * unit(rng) : 1e-4 * unit(rng);
    const Vec3 n = vec(1.0) + Vec3(0, 0, 0.01);
    const bool wall = unit(rng) < 0.3;
    const int type = static_cast<int>(unit(rng) * 4) % 4;
    const int c = wall ? blk.AddWall(type, ri, 2830.0, overlap, n)
                       : blk.AddPair(type, ri, rj, 2830.0, overlap, n);
    blk.b.normal_velocity[c] = unit(rng) - 0.5;
    blk.b.tangential_velocity[c] = vec(0.4);
    blk.b.rolling_velocity[c] = vec(40.0);
    blk.b.normal_stiffness[c] = 1e3 + 1e6 * unit(rng);
    blk.b.normal_damping[c] = unit(rng) < 0.5 ? 0.0 : 0.5 * unit(rng);
    blk.b.normal_force[c] = overlap > 0 ? 10.0 * unit(rng) : 0.0;
    blk.b.adhesion_force[c] = -0.01 * unit(rng);
    blk.b.friction_load[c] = std::max(blk.b.normal_force[c] + blk.b.adhesion_force[c], 0.0);
    for (double& h : blk.history[c]) h = unit(rng) < 0.3 ? 0.0 : 1e-4 * (unit(rng) - 0.3);
    blk.history[c][0] = 20.0 * (unit(rng) - 0.3);  // a force, either side of the cap
  }
  blk.b.dt = 1e-6;
}

// Contact k of `from` as the only contact of a block of its own, its record copied.
void CopyContact(const Block& from, int k, Block& to) {
  to.b = from.b;
  to.history[0] = from.history[k];
  to.b.count = 1;
  auto one = [k](auto& field) { field[0] = field[k]; };
  one(to.b.pair_type), one(to.b.is_wall), one(to.b.overlap), one(to.b.normal);
  one(to.b.normal_velocity), one(to.b.tangential_velocity), one(to.b.rolling_velocity);
  one(to.b.radius_i), one(to.b.radius_j), one(to.b.mass_i), one(to.b.mass_j);
  one(to.b.reduced_radius), one(to.b.reduced_mass), one(to.b.reduced_inertia);
  one(to.b.lever_i), one(to.b.lever_j), one(to.b.normal_stiffness), one(to.b.normal_damping);
  one(to.b.normal_force), one(to.b.adhesion_force), one(to.b.friction_load);
  one(to.b.tangential_force), one(to.b.rolling_torque), one(to.b.elastic_energy);
  to.b.history[0] = to.history[0].data();
}

// The first field of contact k (of a, of b alone) whose bits differ, or "".
std::string FirstDifference(const Block& a, int k, const Block& alone) {
  auto same = [](const auto& x, const auto& y) { return std::memcmp(&x, &y, sizeof x) == 0; };
  if (!same(a.b.normal_stiffness[k], alone.b.normal_stiffness[0])) return "normal_stiffness";
  if (!same(a.b.normal_damping[k], alone.b.normal_damping[0])) return "normal_damping";
  if (!same(a.b.normal_force[k], alone.b.normal_force[0])) return "normal_force";
  if (!same(a.b.adhesion_force[k], alone.b.adhesion_force[0])) return "adhesion_force";
  if (!same(a.b.tangential_force[k], alone.b.tangential_force[0])) return "tangential_force";
  if (!same(a.b.rolling_torque[k], alone.b.rolling_torque[0])) return "rolling_torque";
  if (!same(a.b.elastic_energy[k], alone.b.elastic_energy[0])) return "elastic_energy";
  if (!same(a.history[k], alone.history[0])) return "history";
  return "";
}

// Each pair type its own values: a diagnose knob at a fifth, two fifths, ... of its span,
// a choice parameter at each of its options in turn, any other parameter moved off its
// default (by a factor 1.37, 1.74, 2.11, within its bounds).
std::vector<ParamValues> ValuesPerPairType(const EffectInfo& info) {
  std::vector<ParamValues> out(4, Values(info, {}));
  for (int t = 0; t < 4; ++t) {
    for (size_t p = 0; p < info.params.size(); ++p) {
      const ParamSpec& spec = info.params[p];
      if (!spec.choices.empty()) {
        out[t][p] = static_cast<double>(t % spec.choices.size());
      } else if (spec.diagnose) {
        out[t][p] = spec.diagnose->lo + (spec.diagnose->hi - spec.diagnose->lo) * (t + 1) / 5.0;
      } else if (spec.default_value != 0.0) {
        out[t][p] = std::clamp(spec.default_value * (1.0 + 0.37 * t), spec.min, spec.max);
      } else {
        out[t][p] = spec.min + (spec.max - spec.min) * 0.05 * t;
      }
    }
  }
  return out;
}

TEST(EffectLanes, EveryContactEffectGivesAContactTheSameBitsInAFullBlockAsAlone) {
  int effects = 0;
  for (const EffectEntry& entry : EffectCatalogue()) {
    const EffectInfo& info = entry.info;
    if (info.slot == Slot::kBody) continue;
    ++effects;
    for (const bool defaults : {true, false})
      for (const bool energy : {true, false}) {
        const std::vector<ParamValues> values =
            defaults ? std::vector<ParamValues>(4, Values(info, {})) : ValuesPerPairType(info);
        const BindContext ctx = SceneFor(info);
        std::unique_ptr<ContactEffect> law;
        if (entry.factory.make_normal != nullptr) law = entry.factory.make_normal(ctx, values);
        if (entry.factory.make_contact != nullptr) law = entry.factory.make_contact(ctx, values);
        ASSERT_NE(law, nullptr) << info.name;
        std::mt19937_64 rng(7);
        Block full;
        full.b.compute_energy = energy;
        FillRandomBlock(full, rng);
        std::vector<Block> alone(kBlockCapacity);
        for (int k = 0; k < kBlockCapacity; ++k) CopyContact(full, k, alone[k]);
        law->Compute(full.b);
        for (int k = 0; k < kBlockCapacity; ++k) {
          law->Compute(alone[k].b);
          EXPECT_EQ(FirstDifference(full, k, alone[k]), "")
              << info.name << ", contact " << k << " of the block, energy " << energy
              << (defaults ? ", default values" : ", values per pair type");
        }
      }
  }
  EXPECT_GE(effects, 8);  // the built-in contact effects of docs/physics.md
}

}  // namespace
}  // namespace dem
