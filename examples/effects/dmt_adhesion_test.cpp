// The tutorial's example effect, tested as a built-in one is: one contact block against
// forces computed by hand, its analytic validation case, and its use by name from a scene
// file (with the per-material surface energy it declares) and from a sweep spec, and its
// place among a diagnosis's candidates.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "client/loop/candidates.h"
#include "dem/effects/effect.h"
#include "dem/scenarios/catalog.h"
#include "dem/scenarios/ore.h"
#include "dem/scene/scene.h"
#include "dem/simulation.h"
#include "server/sweep_spec.h"
#include "tests/dem/effects/effect_block.h"

namespace dem {
namespace {

using effect_test::Block;

TEST(DmtAdhesion, PullsTouchingPairsWithTwoPiWRStarFromBothMaterialsSurfaceEnergies) {
  const EffectEntry& entry = effect_test::Entry("dmt_adhesion");
  BindContext ctx = effect_test::TwoMaterials();
  ctx.material_properties = {{{"surface_energy", 0.04}}, {{"surface_energy", 0.09}}};
  const ParamValues plain = effect_test::Values(entry.info, {});
  const ParamValues doubled = effect_test::Values(entry.info, {{"energy_scale", 2.0}});
  // Pair types: ore-ore as given, ore-steel (the wall) at twice the energies.
  std::unique_ptr<ContactEffect> law =
      entry.factory.make_contact(ctx, {plain, doubled, doubled, plain});
  Block blk;
  const int pair = blk.AddPair(effect_test::kOreOre, 2e-3, 3e-3, 2500.0, 1e-6, Vec3::UnitX());
  const int wall = blk.AddPair(effect_test::kOreSteel, 2e-3, 2e-3, 2500.0, 1e-6, Vec3::UnitZ());
  blk.b.is_wall[wall] = true;
  blk.b.reduced_radius[wall] = 2e-3;  // a wall: R* is the sphere's radius
  const int apart = blk.AddPair(effect_test::kOreOre, 2e-3, 3e-3, 2500.0, -1e-7, Vec3::UnitY());
  blk.b.adhesion_force[pair] = -1e-3;  // another adhesion effect's share, which it adds to
  blk.b.dt = 1e-6;
  law->Compute(blk.b);
  // ore-ore: w = 2 sqrt(0.04 x 0.04) = 0.08 J/m^2; R* = 2 x 3 / 5 mm = 1.2 mm.
  EXPECT_NEAR(blk.b.adhesion_force[pair], -1e-3 - 2.0 * kPi * 0.08 * 1.2e-3, 1e-15);
  // ore on steel at scale 2: w = 2 sqrt(0.08 x 0.18) = 0.24 J/m^2; R* = 2 mm.
  EXPECT_NEAR(blk.b.adhesion_force[wall], -2.0 * kPi * 0.24 * 2e-3, 1e-15);
  // DMT acts only in contact: a gap of 0.1 um feels nothing.
  EXPECT_EQ(blk.b.adhesion_force[apart], 0.0);
}

TEST(DmtAdhesion, IsCataloguedWithItsRowRoleDiagnoseSpanAndValidationCase) {
  const EffectEntry& entry = effect_test::Entry("dmt_adhesion");
  EXPECT_EQ(entry.info.slot, Slot::kAdhesion);
  const ParamSpec& scale = entry.info.params[entry.info.ParamIndex("energy_scale")];
  EXPECT_EQ(scale.role, kAttractiveForce);
  ASSERT_TRUE(scale.diagnose.has_value());
  ASSERT_EQ(entry.info.material_properties.size(), 1u);
  EXPECT_EQ(entry.info.material_properties[0].name, "surface_energy");
  ASSERT_NE(entry.validation.run, nullptr);
  for (const ValidationRecord& r : entry.validation.run()) {
    EXPECT_TRUE(r.pass) << r.name << ": measured " << r.measured << ", expected " << r.expected;
  }
}

// Its diagnose span is all it takes to be weighed by `crosscut diagnose` (docs/diagnose.md).
TEST(DmtAdhesion, IsADiagnosisCandidateOfAModelWithoutItWithNoOtherChange) {
  absl::StatusOr<ModelSpec> bare = ParseModelSpec(
      "normal=hysteretic_linear(restitution=0.3) tangential=coulomb_spring(mu_s=0.6) body=gravity");
  ASSERT_TRUE(bare.ok()) << bare.status();
  const std::vector<crosscut::Candidate> candidates = crosscut::ListCandidates(*bare);
  const auto it = std::find_if(candidates.begin(), candidates.end(),
                               [](const crosscut::Candidate& c) { return c.name == "dmt_adhesion"; });
  ASSERT_NE(it, candidates.end());
  EXPECT_EQ(it->parameter, "energy_scale");
  EXPECT_EQ(it->slot, Slot::kAdhesion);
  EXPECT_DOUBLE_EQ(it->span.hi, 3.0);
  absl::StatusOr<std::string> with = crosscut::ModelWithCandidate(*bare, *it, 1.5);
  ASSERT_TRUE(with.ok()) << with.status();
  EXPECT_NE(with->find("adhesion=dmt_adhesion(energy_scale=1.5"), std::string::npos) << *with;
}

constexpr const char* kScene = R"(name: dmt_pair
materials:
  grain: {density: 2830, youngs_modulus: 1.0e7, surface_energy: 0.12}
model: "normal=hysteretic_linear(restitution=0.5) adhesion=dmt_adhesion"
duration: 0.001
particles:
  - explicit: [[0.0025, 0, 0, 0.0025], [-0.0025, 0, 0, 0.0025]]
)";

TEST(DmtAdhesion, IsUsableByNameFromASceneFileWhoseMaterialsGiveItsSurfaceEnergy) {
  absl::StatusOr<Scene> scene = ParseScene(kScene, "dmt_pair.yaml", ".");
  ASSERT_TRUE(scene.ok()) << scene.status();
  ASSERT_EQ(scene->config.materials.size(), 1u);
  EXPECT_EQ(scene->config.materials[0].properties.at("surface_energy"), 0.12);
  absl::StatusOr<std::unique_ptr<Simulation>> sim =
      Simulation::Create(scene->config, scene->particles);
  ASSERT_TRUE(sim.ok()) << sim.status();
  // A misspelt property is refused with the file, line and the allowed names.
  std::string typo = kScene;
  typo.replace(typo.find("surface_energy"), 14, "surface_enrgy");
  absl::StatusOr<Scene> refused = ParseScene(typo, "dmt_pair.yaml", ".");
  ASSERT_FALSE(refused.ok());
  const std::string message(refused.status().message());
  EXPECT_NE(message.find("dmt_pair.yaml:3"), std::string::npos) << message;
  EXPECT_NE(message.find("did you mean 'surface_energy'"), std::string::npos) << message;
}

TEST(DmtAdhesion, IsUsableByNameInASweepSpecAndItsRoleIsTheAttractiveForceFactor) {
  absl::StatusOr<crosscut::SweepPlan> plan = crosscut::PlanSweep(R"(
scenario: sphere_drop
model: "normal=hysteretic_linear(restitution=0.9) adhesion=dmt_adhesion body=gravity"
base: {diameter_mm: 0.5, drop_height_m: 0.0005}
design: {kind: list, points: [{attractive_force: 0}, {attractive_force: 20}]}
)",
                                                                 crosscut::SweepLimits{});
  ASSERT_TRUE(plan.ok()) << plan.status();
  ASSERT_EQ(plan->jobs.size(), 2u);
  std::vector<double> restitution;
  for (const crosscut::PlannedJob& job : plan->jobs) {
    absl::StatusOr<scenario::ScenarioOutcome> outcome = scenario::RunScenario(job.run, {});
    ASSERT_TRUE(outcome.ok()) << outcome.status();
    restitution.push_back(outcome->observables.at("restitution"));
    std::printf("%s: restitution %.4f\n", job.level.c_str(), restitution.back());
  }
  // energy_scale 0 leaves the bounce of e = 0.9; a strong DMT pull takes energy out of it
  // (at 20 x 0.05 J/m^2 the 0.5 mm sphere, pulled with some 40 times its weight, stays).
  EXPECT_NEAR(restitution[0], 0.9, 0.01);
  EXPECT_LT(restitution[1], restitution[0] - 0.05);
}

// The ore of a sweep carries the materials' surface energies (ore, belt, steel): with the
// ore's and the plate's at 0 the strongest energy_scale pulls nothing.
TEST(DmtAdhesion, TakesItsSurfaceEnergyFromTheOreOfASweepSpec) {
  absl::StatusOr<crosscut::SweepPlan> plan = crosscut::PlanSweep(R"(
scenario: sphere_drop
model: "normal=hysteretic_linear(restitution=0.9) adhesion=dmt_adhesion body=gravity"
ore:
  name: dry quartz
  density_kg_m3: 2650
  groups: [{diameter_mm: 0.5, mass_fraction: 1, grade: 1}]
  material_properties: {ore: {surface_energy: 0}, steel: {surface_energy: 0}}
base: {diameter_mm: 0.5, drop_height_m: 0.0005}
design: {kind: list, points: [{attractive_force: 20}]}
)",
                                                                 crosscut::SweepLimits{});
  ASSERT_TRUE(plan.ok()) << plan.status();
  ASSERT_EQ(plan->jobs.size(), 1u);
  absl::StatusOr<scenario::ScenarioOutcome> outcome = scenario::RunScenario(plan->jobs[0].run, {});
  ASSERT_TRUE(outcome.ok()) << outcome.status();
  EXPECT_NEAR(outcome->observables.at("restitution"), 0.9, 0.01);
  // A property no effect declares is refused with its place and the declared names.
  absl::StatusOr<scenario::Ore> bad = scenario::ParseOre(R"(name: x
density_kg_m3: 2650
groups: [{diameter_mm: 1, mass_fraction: 1, grade: 1}]
material_properties:
  ore: {surface_enrgy: 0.1}
)",
                                                         "quartz.yaml");
  ASSERT_FALSE(bad.ok());
  const std::string message(bad.status().message());
  EXPECT_NE(message.find("quartz.yaml:5"), std::string::npos) << message;
  EXPECT_NE(message.find("surface_energy"), std::string::npos) << message;
}

}  // namespace
}  // namespace dem
