// Sweep specs: the paper preset's 75 jobs with paired seeds, the designs, and a clear
// refusal (field, value, allowed range) of every kind of bad spec.
#include "server/sweep_spec.h"

#include <gtest/gtest.h>

#include <set>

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
      RefusedNaming("scenario: cuter", {"unknown scenario 'cuter'", "did you mean 'cutter'"}));
  EXPECT_TRUE(
      RefusedNaming("scenario: cutter\nreplicate: 3", {"replicate", "did you mean 'replicates'"}));
  EXPECT_TRUE(RefusedNaming("scenario: cutter\nreplicates: 0", {"replicates", "'0'", "[1, 100]"}));
  EXPECT_TRUE(RefusedNaming("scenario: cutter\nscale: huge", {"scale", "huge"}));
  EXPECT_TRUE(RefusedNaming("scenario: cutter\nseeds: {policy: random}",
                            {"seeds.policy", "random", "paired"}));
  EXPECT_TRUE(RefusedNaming("scenario: cutter\nbase: {aperture_mm: wide}",
                            {"base.aperture_mm", "'wide'", "number"}));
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
