// Sweep specs: the paper preset's 75 jobs with paired seeds, the designs, and a clear
// refusal (field, value, allowed range) of every kind of bad spec.
#include "server/sweep_spec.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <set>

#include <unistd.h>

namespace crosscut {
namespace {

testing::AssertionResult RefusedNaming(const std::string& yaml,
                                       const std::vector<std::string>& words) {
  absl::StatusOr<SweepPlan> plan = PlanSweep(yaml, SweepLimits{});
  if (plan.ok()) return testing::AssertionFailure() << "accepted:\n" << yaml;
  if (plan.status().code() != absl::StatusCode::kInvalidArgument) {
    return testing::AssertionFailure() << "wrong code: " << plan.status();
  }
  const std::string message(plan.status().message());
  for (const std::string& w : words) {
    if (message.find(w) == std::string::npos) {
      return testing::AssertionFailure() << "message lacks '" << w << "': " << message;
    }
  }
  return testing::AssertionSuccess();
}

TEST(SweepSpec, PaperPresetIsTable2AroundTheBaselineInTriplicateWithPairedSeeds) {
  absl::StatusOr<SweepPlan> plan = PlanSweep(PaperPresetYaml("smoke", 3), SweepLimits{});
  ASSERT_TRUE(plan.ok()) << plan.status();
  ASSERT_EQ(plan->jobs.size(), 75u);
  std::set<std::string> parameters;
  for (const PlannedJob& job : plan->jobs) {
    parameters.insert(job.parameter);
    EXPECT_EQ(job.run.seed, static_cast<uint64_t>(job.replicate));  // paired: replicate k, seed k
    EXPECT_EQ(job.run.parameters.size(), 5u);
    EXPECT_EQ(job.run.parameters.at(job.parameter), *job.level_value);
  }
  EXPECT_EQ(parameters, (std::set<std::string>{"aperture_mm", "velocity_cm_s", "cutter_angle_deg",
                                               "edge_angle_deg", "feed_t_h"}));
  // The first job is aperture 15 mm (the paper's 1 D) with the rest at the baseline.
  const PlannedJob& first = plan->jobs.front();
  EXPECT_EQ(first.run.parameters.at("aperture_mm"), 15.0);
  EXPECT_EQ(first.run.parameters.at("velocity_cm_s"), 45.0);
  EXPECT_EQ(first.run.parameters.at("feed_t_h"), 73.0);
  // Job keys tell jobs apart and repeat for the same job: the baseline is a level of all
  // five parameters, so 21 distinct points x 3 seeds.
  std::set<std::string> keys;
  for (const PlannedJob& job : plan->jobs) keys.insert(job.job_key);
  EXPECT_EQ(keys.size(), 63u);
  EXPECT_EQ(PlanSweep(PaperPresetYaml("smoke", 3), SweepLimits{})->jobs[7].job_key,
            plan->jobs[7].job_key);
}

TEST(SweepSpec, FullFactorialAndListDesigns) {
  absl::StatusOr<SweepPlan> full = PlanSweep(R"(
scenario: lifting_cylinder
replicates: 2
seeds: {policy: distinct, first: 10}
design:
  kind: full_factorial
  factors: {rolling_friction: [0.1, 0.9], sliding_friction: [0.1, 0.9], attractive_force: [0.5, 1.0]}
)",
                                             SweepLimits{});
  ASSERT_TRUE(full.ok()) << full.status();
  ASSERT_EQ(full->jobs.size(), 16u);
  EXPECT_EQ(full->jobs[0].level, "rolling_friction=0.1 sliding_friction=0.1 attractive_force=0.5");
  EXPECT_EQ(full->jobs[15].level, "rolling_friction=0.9 sliding_friction=0.9 attractive_force=1");
  EXPECT_EQ(full->jobs[0].run.seed, 10u);
  EXPECT_EQ(full->jobs[15].run.seed, 25u);
  absl::StatusOr<SweepPlan> list = PlanSweep(R"(
scenario: cutter
base: {feed_t_h: 90}
design: {kind: list, points: [{aperture_mm: 30}, {aperture_mm: 45, velocity_cm_s: 60}]}
)",
                                             SweepLimits{});
  ASSERT_TRUE(list.ok()) << list.status();
  ASSERT_EQ(list->jobs.size(), 2u);
  EXPECT_EQ(list->jobs[1].run.parameters.at("velocity_cm_s"), 60.0);
  EXPECT_EQ(list->jobs[1].run.parameters.at("feed_t_h"), 90.0);
}

TEST(SweepSpec, BadSpecsAreRefusedWithTheFieldTheValueAndTheRange) {
  EXPECT_TRUE(RefusedNaming("scenario: [unclosed", {"not valid YAML"}));
  EXPECT_TRUE(RefusedNaming("scale: smoke", {"scenario", "required", "cutter"}));
  EXPECT_TRUE(
      RefusedNaming("scenario: cuter", {"scenario=cuter must be one of", "did you mean 'cutter'"}));
  EXPECT_TRUE(
      RefusedNaming("scenario: cutter\nreplicate: 3", {"replicate", "did you mean 'replicates'"}));
  EXPECT_TRUE(RefusedNaming("scenario: cutter\nreplicates: 0",
                            {"sweep spec:2: replicates=0 must be in [1, 100]"}));
  EXPECT_TRUE(RefusedNaming("scenario: cutter\nscale: huge", {"scale", "huge"}));
  EXPECT_TRUE(RefusedNaming("scenario: cutter\nseeds: {policy: random}",
                            {"seeds.policy", "random", "paired"}));
  EXPECT_TRUE(RefusedNaming("scenario: cutter\nbase: {aperture_mm: wide}",
                            {"sweep spec:2: base.aperture_mm=wide must be a finite number"}));
  EXPECT_TRUE(RefusedNaming("scenario: cutter\ndesign: {factors: {aperture_mm: [15, 60, 5000]}}",
                            {"design.factors.aperture_mm[2]", "aperture_mm=5000", "must be in"}));
  EXPECT_TRUE(RefusedNaming("scenario: cutter\ndesign: {factors: {aperture: [15]}}",
                            {"unknown parameter 'aperture'", "did you mean 'aperture_mm'"}));
  EXPECT_TRUE(
      RefusedNaming("scenario: cutter\ndesign: {kind: taguchi, factors: {aperture_mm: [15]}}",
                    {"design.kind", "taguchi", "one_factor"}));
  EXPECT_TRUE(RefusedNaming("scenario: cutter\nmodel: \"normal=springy\"", {"normal"}));
  absl::StatusOr<SweepPlan> capped = PlanSweep(PaperPresetYaml("smoke", 3), SweepLimits{10, 1000});
  ASSERT_FALSE(capped.ok());
  EXPECT_NE(capped.status().message().find("75 jobs exceeds the server's cap of 10"),
            std::string::npos)
      << capped.status();
}

}  // namespace
}  // namespace crosscut

namespace crosscut {
namespace {

TEST(SweepSpec, ABadBaseIsBlamedOnTheBaseNotOnTheFirstFactor) {
  EXPECT_TRUE(RefusedNaming(R"(
scenario: cutter
base: {velocity_cm_s: -45}
design: {factors: {aperture_mm: [30, 60]}}
)",
                            {"sweep spec:3: base: ", "velocity_cm_s=-45"}));
  absl::StatusOr<SweepPlan> plan = PlanSweep(R"(
scenario: cutter
base: {velocity_cm_s: -45}
design: {factors: {aperture_mm: [30, 60]}}
)",
                                             SweepLimits{});
  EXPECT_EQ(plan.status().message().find("aperture_mm[0]"), std::string::npos)
      << plan.status().message();
  // A bad level is still the level's.
  EXPECT_TRUE(RefusedNaming(R"(
scenario: cutter
base: {velocity_cm_s: 45}
design: {factors: {aperture_mm: [30, -60]}}
)",
                            {"sweep spec:4: design.factors.aperture_mm[1]: ", "aperture_mm=-60"}));
}

// A spec's errors read `source:line: path=value must be rule`, the source being what the
// caller names the text (crosscut submit gives the spec's file name).
TEST(SweepSpec, NamesTheSourceLineAndFieldOfABadValue) {
  const std::string spec = R"(# a sweep with one bad level
scenario: cutter
scale: smoke
design:
  factors:
    aperture_mm: [15, 30]
    velocity_cm_s: [45, fast]
)";
  absl::StatusOr<SweepPlan> plan = PlanSweep(spec, SweepLimits{}, "sweeps/aperture.yaml");
  ASSERT_FALSE(plan.ok());
  EXPECT_EQ(std::string(plan.status().message()),
            "sweeps/aperture.yaml:7: design.factors.velocity_cm_s[1]=fast must be a finite number");
  EXPECT_EQ(
      std::string(PlanSweep("scenario: cutter\nseeds: {policy: paried}\n", SweepLimits{}, "s.yaml")
                      .status()
                      .message()),
      "s.yaml:2: seeds.policy=paried must be one of paired, distinct; did you mean 'paired'?");
  EXPECT_EQ(std::string(
                PlanSweep("scenario: cutter\nscale: smoke\nscale: paper\n", SweepLimits{}, "s.yaml")
                    .status()
                    .message()),
            "s.yaml:3: scale: key given twice");
}

TEST(SweepSpec, ABadModelIsBlamedOnTheModelOnce) {
  absl::StatusOr<SweepPlan> plan = PlanSweep(R"(
scenario: cutter
model: normal=foo
design: {factors: {aperture_mm: [30, 60]}}
)",
                                             SweepLimits{});
  ASSERT_FALSE(plan.ok());
  const std::string message(plan.status().message());
  EXPECT_EQ(message.rfind("sweep spec:3: model: ", 0), 0u) << message;
  EXPECT_EQ(message.find("model: model:"), std::string::npos) << message;
  EXPECT_EQ(message.find("aperture_mm"), std::string::npos) << message;
  EXPECT_TRUE(PlanSweep("scenario: cutter\nmodel: paper-solution-3\n", SweepLimits{}).ok());
}

TEST(SweepSpec, MinusOneIsARollingFrictionLevelAndIsRefused) {
  EXPECT_TRUE(RefusedNaming(R"(
scenario: lifting_cylinder
design: {factors: {rolling_friction: [-1, 0.69]}}
)",
                            {"design.factors.rolling_friction[0]", "mu_r=-1 must be in [0, 10]"}));
}

TEST(SweepSpec, AnInlineOreTravelsWithEveryJobAndChangesItsKey) {
  const std::string ore =
      "ore:\n  name: three\n  density_kg_m3: 2700\n  groups:\n"
      "    - {diameter_mm: 12, mass_fraction: 0.3, grade: 1.5}\n"
      "    - {diameter_mm: 6, mass_fraction: 0.3, grade: 2.5}\n"
      "    - {diameter_mm: 3, mass_fraction: 0.4, grade: 3.5}\n";
  absl::StatusOr<SweepPlan> paper = PlanSweep("scenario: cutter\n", SweepLimits{});
  absl::StatusOr<SweepPlan> own = PlanSweep("scenario: cutter\n" + ore, SweepLimits{});
  ASSERT_TRUE(paper.ok() && own.ok()) << own.status();
  ASSERT_TRUE(own->jobs[0].run.ore.has_value());
  EXPECT_EQ(own->jobs[0].run.ore->groups.size(), 3u);
  EXPECT_FALSE(paper->jobs[0].run.ore.has_value());
  EXPECT_NE(own->jobs[0].job_key, paper->jobs[0].job_key);
  // The paper-ore job's key is what it was before ores existed, so stored results stay
  // reusable: scenario|scale|model|seed| and no parameters.
  EXPECT_EQ(paper->jobs[0].job_key, Fnv1a64Hex("cutter|smoke||1|"));
  EXPECT_TRUE(RefusedNaming("scenario: cutter\n" + ore + "    - {diameter_mm: 1, grade: 1}\n",
                            {"sweep spec:9: ore.groups[3].mass_fraction: required"}));
  EXPECT_TRUE(
      RefusedNaming("scenario: cutter\nore: mine.yaml\n",
                    {"sweep spec:2: ore=mine.yaml must be the ore's map", "crosscut submit"}));
}

TEST(SweepSpec, AnOreFileNamedInTheSpecIsInlinedRelativeToTheSpec) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("crosscut_ore_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "mine.yaml")
      << "name: mine\ndensity_kg_m3: 3000\ngroups:\n"
         "  - {diameter_mm: 10, mass_fraction: 0.5, grade: 1}\n"
         "  - {diameter_mm: 5, mass_fraction: 0.5, grade: 2}\n";
  absl::StatusOr<std::string> inlined =
      InlineOreFile("scenario: cutter\nore: mine.yaml\n", dir.string());
  ASSERT_TRUE(inlined.ok()) << inlined.status();
  absl::StatusOr<SweepPlan> plan = PlanSweep(*inlined, SweepLimits{});
  ASSERT_TRUE(plan.ok()) << plan.status() << "\n" << *inlined;
  EXPECT_EQ(plan->jobs[0].run.ore->name, "mine");
  EXPECT_EQ(plan->jobs[0].run.ore->density_kg_m3, 3000.0);
  // The ore takes the file name's place on its line, so later lines keep their numbers.
  absl::StatusOr<std::string> lined = InlineOreFile(
      "scenario: cutter\nore: mine.yaml  # ours\nreplicates: 0\n", dir.string(), "spec.yaml");
  ASSERT_TRUE(lined.ok()) << lined.status();
  EXPECT_EQ(std::string(PlanSweep(*lined, SweepLimits{}, "spec.yaml").status().message()),
            "spec.yaml:3: replicates=0 must be in [1, 100]")
      << *lined;
  absl::StatusOr<std::string> missing = InlineOreFile("scenario: cutter\nore: none.yaml\n", dir.string());
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.status().message().find("none.yaml: cannot be read"), std::string::npos)
      << missing.status().message();
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace crosscut

namespace crosscut {
namespace {

TEST(SweepSpec, AListPointNamingItsScenarioRunsInThatScenarioOnly) {
  absl::StatusOr<SweepPlan> plan = PlanSweep(
      "scenario: [lifting_cylinder, cutter]\nreplicates: 2\ndesign:\n  kind: list\n  points:\n"
      "    - {scenario: lifting_cylinder}\n    - {scenario: cutter, aperture_mm: 15}\n"
      "    - {rolling_friction: 0.3}\n",
      SweepLimits{});
  ASSERT_TRUE(plan.ok()) << plan.status();
  // 1 point in the cylinder, 1 in the cutter, 1 in both; 2 replicates each.
  ASSERT_EQ(plan->jobs.size(), 8u);
  EXPECT_EQ(plan->jobs[0].run.scenario, "lifting_cylinder");
  EXPECT_EQ(plan->jobs[0].level, "defaults");
  EXPECT_TRUE(plan->jobs[0].run.parameters.empty());
  EXPECT_EQ(plan->jobs[4].run.scenario, "cutter");
  EXPECT_EQ(plan->jobs[4].run.parameters.at("aperture_mm"), 15.0);
  EXPECT_TRUE(RefusedNaming(
      "scenario: cutter\ndesign:\n  kind: list\n  points:\n    - {scenario: shear_box}\n",
      {"sweep spec:5: design.points[0].scenario=shear_box must be one of the sweep's scenarios: "
       "cutter"}));
}

TEST(SweepSpec, AListPointNamingItsModelRunsThatModelAndKeepsItsOwnJobKey) {
  absl::StatusOr<SweepPlan> plan = PlanSweep(
      "scenario: sphere_drop\nmodel: paper\ndesign:\n  kind: list\n  points:\n"
      "    - {drop_height_m: 0.1}\n"
      "    - {drop_height_m: 0.1, model: \"normal=hysteretic_linear(restitution=0.5) "
      "tangential=coulomb_spring(mu_s=0.5) body=gravity\"}\n",
      SweepLimits{});
  ASSERT_TRUE(plan.ok()) << plan.status();
  ASSERT_EQ(plan->jobs.size(), 2u);
  EXPECT_EQ(plan->jobs[0].run.model_spec, "paper");
  EXPECT_NE(plan->jobs[1].run.model_spec.find("restitution=0.5"), std::string::npos);
  EXPECT_EQ(plan->jobs[1].run.parameters.at("drop_height_m"), 0.1);
  // Same condition and seed, another model: another job, and its row says which model.
  EXPECT_NE(plan->jobs[0].job_key, plan->jobs[1].job_key);
  EXPECT_NE(plan->jobs[0].level, plan->jobs[1].level);
  EXPECT_NE(plan->jobs[1].level.find("model=normal=hysteretic_linear"), std::string::npos);
  EXPECT_TRUE(RefusedNaming(
      "scenario: sphere_drop\ndesign:\n  kind: list\n  points:\n"
      "    - {drop_height_m: 0.1, model: \"normal=springy\"}\n",
      {"sweep spec:5: design.points[0].model", "springy"}));
}

}  // namespace
}  // namespace crosscut
