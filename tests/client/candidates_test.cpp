// The diagnosis's candidates are read off the catalogue: what the paper model lacks, what
// a bare model lacks, the calibrated knobs re-tuned beside them, and models built with one.
#include "client/loop/candidates.h"

#include <gtest/gtest.h>

#include <algorithm>

#include "dem/scenarios/common.h"

namespace crosscut {
namespace {

std::vector<std::string> NamesOf(const std::vector<Candidate>& candidates) {
  std::vector<std::string> names;
  for (const Candidate& c : candidates) names.push_back(c.name);
  return names;
}

dem::ModelSpec Model(const std::string& text) {
  absl::StatusOr<dem::ModelSpec> m = dem::scenario::ParseModelOrName(text);
  EXPECT_TRUE(m.ok()) << m.status();
  return *m;
}

const char* kBare =
    "normal=hysteretic_linear(restitution=0.3) tangential=coulomb_spring(mu_s=0.6) body=gravity";

TEST(Candidates, ThePaperModelLacksWallAdhesionCapillaryBridgesAndDragAndHoldsThreeFixed) {
  const std::vector<Candidate> all = ListCandidates(Model("paper"));
  EXPECT_EQ(NamesOf(all),
            (std::vector<std::string>{"adhesion_wall", "capillary_bridge", "air_drag",
                                      "hysteretic_linear.restitution", "rolling_epsd.damping_ratio",
                                      "adhesion_constant.distance_fraction"}));
  // The rolling slot is taken (rolling_constant would replace, not add); gravity has no
  // diagnose span; the calibrated mu_s, mu_r and f are re-tuned, not candidates.
  const Candidate& wall = all[0];
  EXPECT_EQ(wall.kind, CandidateKind::kAddedEffect);
  EXPECT_EQ(wall.parameter, "f");
  EXPECT_DOUBLE_EQ(wall.span.lo, 0.0);
  EXPECT_DOUBLE_EQ(wall.span.hi, 2.0);
  EXPECT_FALSE(wall.log_scale);
  const Candidate& bridge = all[1];
  EXPECT_EQ(bridge.parameter, "liquid_fraction");
  EXPECT_TRUE(bridge.log_scale);  // 0.001 to 0.1
  EXPECT_EQ(StrengthLevels(bridge), (std::vector<double>{0.001, 0.01, 0.1}));
  const Candidate& restitution = all[3];
  EXPECT_EQ(restitution.kind, CandidateKind::kFreedParameter);
  EXPECT_DOUBLE_EQ(restitution.base_value, 0.3);  // the paper's
  EXPECT_DOUBLE_EQ(all[5].base_value, 0.5);       // distance_fraction's default
}

TEST(Candidates, ABareModelHasEveryRollingAndAdhesionLawAsACandidate) {
  const std::vector<Candidate> all = ListCandidates(Model(kBare));
  EXPECT_EQ(NamesOf(all), (std::vector<std::string>{"rolling_constant", "rolling_epsd",
                                                    "adhesion_constant", "adhesion_wall",
                                                    "capillary_bridge", "air_drag",
                                                    "hysteretic_linear.restitution"}));
  EXPECT_EQ(all[0].parameter, "mu_r");
  EXPECT_EQ(StrengthLevels(all[0]).front(), 0.02);
  // Only mu_s declares a role in the bare model.
  const std::vector<RetuneKnob> knobs = RetuneKnobs(Model(kBare));
  ASSERT_EQ(knobs.size(), 1u);
  EXPECT_EQ(knobs[0].role, "sliding_friction");
  EXPECT_DOUBLE_EQ(knobs[0].value, 0.6);
  EXPECT_NEAR(knobs[0].step, 0.11, 1e-12);  // a tenth of the diagnose span 0.1 to 1.2
}

TEST(Candidates, ThePaperModelRetunesItsThreeCalibratedQuantities) {
  const std::vector<RetuneKnob> knobs = RetuneKnobs(Model("paper"));
  ASSERT_EQ(knobs.size(), 3u);
  EXPECT_EQ(knobs[0].role, "sliding_friction");
  EXPECT_DOUBLE_EQ(knobs[0].value, 0.9);
  EXPECT_EQ(knobs[1].role, "rolling_friction");
  EXPECT_DOUBLE_EQ(knobs[1].value, 0.69);
  EXPECT_NEAR(knobs[1].step, 0.098, 1e-12);
  EXPECT_EQ(knobs[2].role, "attractive_force");
  EXPECT_DOUBLE_EQ(knobs[2].value, 0.58);
  // With wall adhesion added two effects declare the attractive force: it is not re-tuned.
  absl::StatusOr<std::string> both = ModelWithCandidate(
      Model("paper"), ListCandidates(Model("paper"))[0], 0.4);
  ASSERT_TRUE(both.ok()) << both.status();
  EXPECT_EQ(RetuneKnobs(Model(*both)).size(), 2u);
}

TEST(Candidates, AModelWithACandidateCarriesItAtItsStrengthAndRunsAsASpec) {
  const dem::ModelSpec bare = Model(kBare);
  const std::vector<Candidate> all = ListCandidates(bare);
  absl::StatusOr<std::string> rolled = ModelWithCandidate(bare, all[1], 0.25);
  ASSERT_TRUE(rolled.ok()) << rolled.status();
  EXPECT_NE(rolled->find("rolling=rolling_epsd(mu_r=0.25"), std::string::npos) << *rolled;
  absl::StatusOr<std::string> dragged = ModelWithCandidate(bare, all[5], 6.0);
  ASSERT_TRUE(dragged.ok()) << dragged.status();
  EXPECT_NE(dragged->find("air_drag(air_density=6"), std::string::npos) << *dragged;
  EXPECT_NE(dragged->find("body=gravity"), std::string::npos);
  absl::StatusOr<std::string> bouncy = ModelWithCandidate(bare, all[6], 0.7);
  ASSERT_TRUE(bouncy.ok()) << bouncy.status();
  EXPECT_NE(bouncy->find("restitution=0.7"), std::string::npos) << *bouncy;
  EXPECT_EQ(bouncy->find("restitution=0.3"), std::string::npos);
}

TEST(Candidates, AnUnknownNameInCandidatesOrExcludeIsRefusedWithDidYouMean) {
  const std::vector<Candidate> all = ListCandidates(Model(kBare));
  absl::StatusOr<std::vector<Candidate>> only = SelectCandidates(all, {"adhesion_wal"}, {});
  ASSERT_FALSE(only.ok());
  EXPECT_NE(only.status().message().find("--candidates: adhesion_wal must be a candidate"),
            std::string::npos)
      << only.status();
  EXPECT_NE(only.status().message().find("did you mean 'adhesion_wall'?"), std::string::npos);
  absl::StatusOr<std::vector<Candidate>> rest =
      SelectCandidates(all, {}, {"rolling_constant", "air_drag"});
  ASSERT_TRUE(rest.ok()) << rest.status();
  EXPECT_EQ(rest->size(), all.size() - 2);
  EXPECT_FALSE(SelectCandidates(all, {}, {"drag"}).ok());
}

}  // namespace
}  // namespace crosscut
