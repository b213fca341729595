#include "dem/model_spec.h"

#include <gtest/gtest.h>

namespace dem {
namespace {

constexpr const char* kPaperModel =
    "normal=hysteretic_linear(restitution=0.3) tangential=coulomb_spring(mu_s=0.9) "
    "rolling=rolling_epsd(mu_r=0.69) adhesion=adhesion_constant(f=0.58) body=gravity";

TEST(ModelSpec, CanonicalSpecPrintsBackUnchanged) {
  absl::StatusOr<ModelSpec> spec = ParseModelSpec(kPaperModel);
  ASSERT_TRUE(spec.ok()) << spec.status();
  EXPECT_EQ(spec->ToString(), kPaperModel);
  absl::StatusOr<ModelSpec> again = ParseModelSpec(spec->ToString());
  ASSERT_TRUE(again.ok());
  EXPECT_EQ(again->ToString(), kPaperModel);
}

TEST(ModelSpec, ChoiceParametersPrintByName) {
  const std::string text =
      "normal=linear_dashpot(restitution=0.3,stiffness=hooke,characteristic_velocity=2) "
      "tangential=coulomb_spring(mu_s=0.5,dashpot=on,spring_update=project) friction_load=net";
  absl::StatusOr<ModelSpec> spec = ParseModelSpec(text);
  ASSERT_TRUE(spec.ok()) << spec.status();
  EXPECT_EQ(spec->ToString(), text);
}

TEST(ModelSpec, UnknownEffectIsNamedWithSuggestionAndAllowedValues) {
  absl::StatusOr<ModelSpec> spec = ParseModelSpec("normal=hysteretc_linear(restitution=0.3)");
  ASSERT_FALSE(spec.ok());
  const std::string message(spec.status().message());
  EXPECT_NE(message.find("hysteretc_linear"), std::string::npos) << message;
  EXPECT_NE(message.find("did you mean 'hysteretic_linear'"), std::string::npos) << message;
  EXPECT_NE(message.find("linear_dashpot"), std::string::npos) << message;
}

TEST(ModelSpec, EffectInWrongSlotIsRefused) {
  absl::StatusOr<ModelSpec> spec = ParseModelSpec("normal=rolling_epsd(mu_r=0.3)");
  ASSERT_FALSE(spec.ok());
  EXPECT_NE(std::string(spec.status().message()).find("belongs in slot rolling"), std::string::npos)
      << spec.status();
}

TEST(ModelSpec, MissingRequiredParameterIsNamedWithRange) {
  absl::StatusOr<ModelSpec> spec = ParseModelSpec("normal=hysteretic_linear");
  ASSERT_FALSE(spec.ok());
  const std::string message(spec.status().message());
  EXPECT_NE(message.find("missing parameter 'restitution'"), std::string::npos) << message;
  EXPECT_NE(message.find("[0.01, 1]"), std::string::npos) << message;
}

TEST(ModelSpec, OutOfRangeParameterNamesValueAndRange) {
  absl::StatusOr<ModelSpec> spec = ParseModelSpec("normal=hysteretic_linear(restitution=1.5)");
  ASSERT_FALSE(spec.ok());
  const std::string message(spec.status().message());
  EXPECT_NE(message.find("restitution=1.5 must be in [0.01, 1]"), std::string::npos) << message;
}

TEST(ModelSpec, UnknownParameterAndSlotAreRefused) {
  EXPECT_FALSE(ParseModelSpec("normal=hysteretic_linear(restitution=0.3,mu=1)").ok());
  absl::StatusOr<ModelSpec> spec = ParseModelSpec("normal=hysteretic_linear(restitution=0.3) rolls=rolling_epsd(mu_r=1)");
  ASSERT_FALSE(spec.ok());
  EXPECT_NE(std::string(spec.status().message()).find("did you mean 'rolling'"), std::string::npos);
}

TEST(ModelSpec, NormalSlotIsRequiredAndSingleSlotsHoldOneEffect) {
  EXPECT_FALSE(ParseModelSpec("body=gravity").ok());
  EXPECT_FALSE(ParseModelSpec("normal=hysteretic_linear(restitution=0.3) "
                              "normal=linear_dashpot(restitution=0.3)").ok());
}

}  // namespace
TEST(ModelSpec, EveryParameterWrittenOutParsesBackAndKeepsWhatWasGiven) {
  // Every effect of the catalogue with all its parameters at their defaults: the full
  // form parses and prints back unchanged (no default lies outside its own range).
  for (const EffectEntry& e : EffectCatalogue()) {
    std::string given;
    for (const ParamSpec& p : e.info.params) {
      if (p.required) given += (given.empty() ? "" : ",") + p.name + "=" + FormatParamValue(p, p.min);
    }
    const std::string use = std::string(SlotName(e.info.slot)) + "=" + e.info.name +
                            (given.empty() ? "" : "(" + given + ")");
    // A model needs its normal law; other effects join the paper's.
    const std::string text =
        e.info.slot == Slot::kNormal ? use : "normal=hysteretic_linear(restitution=0.3) " + use;
    absl::StatusOr<ModelSpec> spec = ParseModelSpec(text);
    ASSERT_TRUE(spec.ok()) << text << ": " << spec.status();
    const std::string full = WithEveryParameter(*spec).ToString();
    absl::StatusOr<ModelSpec> back = ParseModelSpec(full);
    ASSERT_TRUE(back.ok()) << full << ": " << back.status();
    EXPECT_EQ(back->ToString(), full);
  }
  absl::StatusOr<ModelSpec> paper = ParseModelSpec(kPaperModel);
  ASSERT_TRUE(paper.ok()) << paper.status();
  const std::string full = WithEveryParameter(*paper).ToString();
  EXPECT_NE(full.find(" rolling=rolling_epsd(mu_r=0.69,stiffness_ratio=1,"), std::string::npos)
      << full;
}

}  // namespace dem
