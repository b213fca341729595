// The signature sweep: its rows (the measured ones, then the other observables of the
// measured conditions), its design models (the model as it is under its stored text), and
// the sweep spec, which the server plans into one job per model, condition and replicate.
#include "client/loop/signature.h"

#include <gtest/gtest.h>

#include "dem/scenarios/common.h"
#include "dem/scenarios/ore.h"
#include "server/sweep_spec.h"

namespace crosscut {
namespace {

const char* kBare =
    "normal=hysteretic_linear(restitution=0.3) tangential=coulomb_spring(mu_s=0.6) body=gravity";

std::vector<dem::scenario::Measurement> TwoDrops() {
  dem::scenario::Measurement a;
  a.scenario = "sphere_drop";
  a.condition = {{"drop_height_m", 0.2}};
  a.observable = "rebound_ratio";
  a.value = 0.09;
  a.sd = 0.002;
  a.unit = "1";
  dem::scenario::Measurement b = a;
  b.condition = {{"drop_height_m", 0.5}};
  return {a, b};
}

TEST(Signature, RowsAreTheMeasuredOnesThenTheOtherObservablesOfTheirConditions) {
  absl::StatusOr<std::vector<SignatureRow>> rows =
      SignatureRows(TwoDrops(), dem::scenario::PaperOre());
  ASSERT_TRUE(rows.ok()) << rows.status();
  // 2 measured, then 4 more observables of the sphere drop at each of the 2 conditions.
  ASSERT_EQ(rows->size(), 2u + 2u * 4u);
  EXPECT_EQ((*rows)[0].measured, 0);
  EXPECT_EQ((*rows)[1].measured, 1);
  for (size_t i = 2; i < rows->size(); ++i) {
    EXPECT_EQ((*rows)[i].measured, -1);
    EXPECT_NE((*rows)[i].observable, "rebound_ratio");
  }
  EXPECT_EQ((*rows)[0].Label(), "sphere_drop.rebound_ratio at drop_height_m=0.2");
}

TEST(Signature, TheSweepRunsEveryDesignModelAtEveryConditionAndTheModelAsItIsUnderItsStoredText) {
  absl::StatusOr<dem::ModelSpec> model = dem::scenario::ParseModelOrName(kBare);
  ASSERT_TRUE(model.ok());
  const std::string stored = dem::WithEveryParameter(*model).ToString();
  std::vector<Candidate> candidates = ListCandidates(*model);
  candidates.resize(2);  // rolling_constant, rolling_epsd
  const std::vector<RetuneKnob> knobs = RetuneKnobs(*model);  // mu_s
  absl::StatusOr<std::vector<std::vector<std::string>>> models =
      DesignModels(*model, stored, candidates, knobs);
  ASSERT_TRUE(models.ok()) << models.status();
  ASSERT_EQ(models->size(), 2u);
  // 1 + 2k points of the model as it is, 3 + 2k of the candidate (k = 1).
  ASSERT_EQ((*models)[0].size(), 8u);
  EXPECT_EQ((*models)[0][0], stored);
  EXPECT_EQ((*models)[1][0], stored);
  EXPECT_EQ((*models)[0][1], (*models)[1][1]);  // the shared points are the same models
  EXPECT_NE((*models)[0][3].find("rolling=rolling_constant(mu_r=0.02"), std::string::npos)
      << (*models)[0][3];
  absl::StatusOr<std::vector<SignatureRow>> rows =
      SignatureRows(TwoDrops(), dem::scenario::PaperOre());
  ASSERT_TRUE(rows.ok());
  const std::vector<std::string> yamls =
      SignatureSpecYamls(*rows, *models, "signatures", "smoke", 2, SweepLimits{}.max_jobs);
  ASSERT_EQ(yamls.size(), 1u);
  const std::string& yaml = yamls[0];
  absl::StatusOr<SweepPlan> plan = PlanSweep(yaml, SweepLimits{});
  ASSERT_TRUE(plan.ok()) << plan.status() << "\n" << yaml;
  // Distinct models: 3 shared + 5 + 5 = 13, at 2 conditions, 2 replicates each.
  EXPECT_EQ(plan->jobs.size(), 13u * 2u * 2u);
  EXPECT_EQ(plan->jobs[0].run.model_spec, stored);
  EXPECT_EQ(plan->jobs[0].run.seed, 1u);
  EXPECT_EQ(plan->jobs[1].run.seed, 2u);
  // Under a cap of 20 jobs a sweep (4 a model), five models a sweep: 13 in three sweeps of
  // 5, 5 and 3 models, none split and none twice.
  const std::vector<std::string> split =
      SignatureSpecYamls(*rows, *models, "signatures", "smoke", 2, 20);
  ASSERT_EQ(split.size(), 3u);
  std::vector<std::string> seen;
  for (const std::string& part : split) {
    absl::StatusOr<SweepPlan> p = PlanSweep(part, SweepLimits{});
    ASSERT_TRUE(p.ok()) << p.status();
    EXPECT_LE(p->jobs.size(), 20u);
    for (const PlannedJob& job : p->jobs) {
      if (std::find(seen.begin(), seen.end(), job.run.model_spec) == seen.end())
        seen.push_back(job.run.model_spec);
    }
  }
  EXPECT_EQ(seen.size(), 13u);
  EXPECT_NE(split[2].find("signatures (3 of 3)"), std::string::npos);
}

}  // namespace
}  // namespace crosscut
