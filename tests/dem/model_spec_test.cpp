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
}  // namespace dem
