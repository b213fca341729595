// The scenario catalogue that sweep jobs go through: names with "did you mean", the
// particle cap, the sphere drop against the restitution it was given, and the sphere roll
// against the sliding-to-rolling transition and rolling resistance's stopping distance.
#include "dem/scenarios/catalog.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <regex>

#include "absl/strings/str_format.h"
#include "dem/simulation.h"

namespace dem::scenario {
namespace {

TEST(ScenarioCatalog, TheKernelVersionNamesTheProjectVersionTheCommitAndTheInstructionSet) {
  // scripts/kernel_version.cmake writes it at every build: a commit of 10 hex digits (with
  // a hash of the uncommitted change to dem/ or data/ after it, if any), or "nogit".
  const std::regex form(
      R"(^[0-9]+\.[0-9]+\.[0-9]+\+([0-9a-f]{10}(-dirty\.[0-9a-f]{8})?|nogit)\.(baseline|x86-64-v3|x86-64-v4|native)$)");
  EXPECT_TRUE(std::regex_match(std::string(KernelVersion()), form)) << KernelVersion();
}

TEST(ScenarioCatalog, EveryScenarioListsItsParametersWithUnits) {
  for (const std::string& name : ScenarioNames()) {
    absl::StatusOr<std::vector<ScenarioParameter>> parameters = ScenarioParameters(name);
    ASSERT_TRUE(parameters.ok()) << name;
    EXPECT_FALSE(parameters->empty()) << name;
    for (const ScenarioParameter& p : *parameters)
      EXPECT_FALSE(p.unit.empty()) << name << "." << p.name;
  }
  EXPECT_EQ(ScenarioParameters("cuter").status().code(), absl::StatusCode::kNotFound);
}

TEST(ScenarioCatalog, UnknownParametersAndBadValuesAreRefusedByName) {
  ScenarioRun run;
  run.scenario = "cutter";
  run.parameters = {{"apperture_mm", 30}};
  absl::Status s = ValidateScenarioRun(run);
  EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(s.message().find("did you mean 'aperture_mm'"), std::string::npos) << s;
  run.parameters = {{"aperture_mm", -1}};
  s = ValidateScenarioRun(run);
  EXPECT_NE(s.message().find("aperture_mm=-1"), std::string::npos) << s;
  run.parameters = {{"cuts", 2.5}};
  s = ValidateScenarioRun(run);
  EXPECT_NE(s.message().find("cuts=2.5 must be a whole number in [1, 50]"), std::string::npos) << s;
  run.parameters = {{"cuts", 4}};
  EXPECT_TRUE(ValidateScenarioRun(run).ok()) << ValidateScenarioRun(run);
  run.scenario = "lifting_cylinder";
  run.parameters = {{"rolling_friction", 0.5}, {"fill_fraction", 0.5}};
  EXPECT_TRUE(ValidateScenarioRun(run).ok()) << ValidateScenarioRun(run);
  run.max_particles = -5;
  EXPECT_NE(ValidateScenarioRun(run).message().find("max_particles=-5"), std::string::npos);
}

TEST(ScenarioCatalog, AJobBeyondTheParticleCapFailsWithTheCapNamed) {
  ScenarioRun run;
  run.scenario = "cutter";
  run.scale = Scale::kSmoke;
  run.max_particles = 50;
  absl::StatusOr<ScenarioOutcome> outcome = RunScenario(run, {});
  ASSERT_FALSE(outcome.ok());
  EXPECT_EQ(outcome.status().code(), absl::StatusCode::kResourceExhausted);
  EXPECT_NE(outcome.status().message().find("max_particles=50"), std::string::npos)
      << outcome.status();
}

// steps_per_stage, the numerics every particle scenario takes, sets dt = t_resolved / N:
// half the steps per stage, twice the step. Off the whole numbers from the floor up it is
// refused.
TEST(ScenarioCatalog, StepsPerStageSetTheTimeStepAndOnlyWholeNumbersFromTheFloorAreTaken) {
  ScenarioRun run;
  run.scenario = "sphere_drop";
  absl::StatusOr<ScenarioOutcome> fine = RunScenario(run, {});
  ASSERT_TRUE(fine.ok()) << fine.status();
  run.parameters = {{"steps_per_stage", 5}};
  absl::StatusOr<ScenarioOutcome> coarse = RunScenario(run, {});
  ASSERT_TRUE(coarse.ok()) << coarse.status();
  EXPECT_DOUBLE_EQ(coarse->time_step_s, fine->time_step_s * kDefaultStepsPerResolvedTime / 5.0);
  for (double bad : {3.0, 5.5, 1001.0}) {
    run.parameters = {{"steps_per_stage", bad}};
    const absl::Status s = ValidateScenarioRun(run);
    EXPECT_NE(s.message().find(absl::StrFormat("steps_per_stage=%g must be a whole number in "
                                               "[4, 1000]", bad)),
              std::string::npos)
        << s;
  }
}

// The stream scenarios (cutter, lab tests) default to the N measured within their noise; the
// sphere tests, checked against their laws with no noise to hide an error, keep the kernel's.
TEST(ScenarioCatalog, TheStreamScenariosTakeFiveStepsPerStageAndTheSphereTestsTheKernelsTen) {
  const auto default_of = [](const std::string& scenario) {
    for (const ScenarioParameter& p : *ScenarioParameters(scenario))
      if (p.name == "steps_per_stage") return p.default_value.value_or(-1);
    return -2.0;
  };
  for (const char* stream : {"cutter", "lifting_cylinder", "shear_box", "draw_down"})
    EXPECT_EQ(default_of(stream), 5.0) << stream;
  for (const char* sphere : {"sphere_drop", "sphere_roll", "sphere_pair"})
    EXPECT_EQ(default_of(sphere), 10.0) << sphere;
}

// Without adhesion or rolling resistance a sphere dropped on the plate rebounds to e^2 of
// its drop height (hysteretic linear spring, e = 0.3 against steel, gravity only).
TEST(ScenarioCatalog, SphereDropReboundsToRestitutionSquared) {
  ScenarioRun run;
  run.scenario = "sphere_drop";
  run.model_spec = "normal=hysteretic_linear(restitution=0.3) body=gravity";
  run.parameters = {{"drop_height_m", 0.05}};
  absl::StatusOr<ScenarioOutcome> outcome = RunScenario(run, {});
  ASSERT_TRUE(outcome.ok()) << outcome.status();
  EXPECT_NEAR(outcome->observables.at("impact_speed_m_s"), std::sqrt(2 * 9.81 * 0.05), 0.01);
  EXPECT_NEAR(outcome->observables.at("rebound_ratio"), 0.09, 0.09 * 0.03);
  EXPECT_NEAR(outcome->observables.at("restitution"), 0.3, 0.005);
}

// A sphere dropped spinning at 500 rad/s about a horizontal axis slides through the whole
// impact, so a rolling law is at its cap mu_r R F_n throughout and takes a spin of
// mu_r R J_n / I = 2.5 mu_r v_in (1 + e) / R (I = 2/5 m R^2, J_n = m v_in (1 + e)) besides
// what friction takes; type A and type C alike. At 100 rad/s they part: the constant torque
// of mu_r 0.3 stops the spin in the contact, while the spring, wound only as far as the
// rolling has turned it, leaves the sphere turned back by the tangential spring as without
// a rolling law.
TEST(ScenarioCatalog,
     ASpinningDropLosesMuRTimesItsNormalImpulseToRollingAndOnlyTheConstantTorqueStopsASlowSpin) {
  const std::string base =
      "normal=hysteretic_linear(restitution=0.3) tangential=coulomb_spring(mu_s=0.6) ";
  const auto spin_after = [&](const std::string& rolling, double spin) {
    ScenarioRun run;
    run.scenario = "sphere_drop";
    run.model_spec = base + rolling + " body=gravity";
    run.parameters = {{"spin_rad_s", spin}};
    absl::StatusOr<ScenarioOutcome> out = RunScenario(run, {});
    EXPECT_TRUE(out.ok()) << out.status();
    return out.ok() ? *out : ScenarioOutcome{};
  };
  const ScenarioOutcome free = spin_after("", 500.0);
  const double radius = 0.005, v_in = free.observables.at("impact_speed_m_s");
  const double e = free.observables.at("restitution");
  for (double mu_r : {0.05, 0.3}) {
    const double expected = 2.5 * mu_r * v_in * (1.0 + e) / radius;
    for (const char* law : {"rolling_constant", "rolling_epsd"}) {
      const ScenarioOutcome braked =
          spin_after(absl::StrFormat("rolling=%s(mu_r=%g)", law, mu_r), 500.0);
      const double taken =
          free.observables.at("rebound_spin_rad_s") - braked.observables.at("rebound_spin_rad_s");
      EXPECT_NEAR(taken, expected, 0.02 * expected) << law << " mu_r=" << mu_r;
    }
  }
  const double constant =
      spin_after("rolling=rolling_constant(mu_r=0.3)", 100.0).observables.at("rebound_spin_rad_s");
  const double spring =
      spin_after("rolling=rolling_epsd(mu_r=0.3)", 100.0).observables.at("rebound_spin_rad_s");
  const double without = spin_after("", 100.0).observables.at("rebound_spin_rad_s");
  EXPECT_LT(std::abs(constant), 2.0);
  EXPECT_LT(spring, -20.0);
  EXPECT_LT(without, -20.0);
}

// A sphere launched sliding with no spin: friction mu decelerates it (mu g) and spins it
// up; a constant rolling torque mu_r R m g (rolling_constant) brakes the spin. The slide
// ends when v = R w, at t1 = v0 / (g (mu + 5/2 (mu - mu_r))); rolling then decelerates at
// 5/7 mu_r g. Without rolling resistance it rolls on at 5/7 v0 (any mu).
TEST(ScenarioCatalog, ASphereLaunchedSlidingRollsAtFiveSeventhsAndStopsWhereRollingResistanceSays) {
  const double v0 = 0.4, mu = 0.5, g = 9.81;
  ScenarioRun run;
  run.scenario = "sphere_roll";
  run.model_spec = "normal=hysteretic_linear(restitution=0.3) tangential=coulomb_spring(mu_s=0.6) body=gravity";
  run.parameters = {{"launch_speed_m_s", v0}, {"wall_friction", mu}, {"max_time_s", 0.5}};
  absl::StatusOr<ScenarioOutcome> free = RunScenario(run, {});
  ASSERT_TRUE(free.ok()) << free.status();
  EXPECT_NEAR(free->observables.at("rolling_speed_m_s"), 5.0 / 7.0 * v0, 0.005 * v0);
  EXPECT_FALSE(free->static_reached);  // nothing stops it
  const double mu_r = 0.05;
  run.model_spec = "normal=hysteretic_linear(restitution=0.3) tangential=coulomb_spring(mu_s=0.6) "
                   "rolling=rolling_constant(mu_r=0.05) body=gravity";
  run.parameters["max_time_s"] = 5.0;
  absl::StatusOr<ScenarioOutcome> braked = RunScenario(run, {});
  ASSERT_TRUE(braked.ok()) << braked.status();
  const double t1 = v0 / (g * (mu + 2.5 * (mu - mu_r)));
  const double v1 = v0 - mu * g * t1;
  const double slide = v0 * t1 - 0.5 * mu * g * t1 * t1;
  const double roll = v1 * v1 / (2.0 * 5.0 / 7.0 * mu_r * g);
  EXPECT_NEAR(braked->observables.at("rolling_speed_m_s"), v1, 0.005 * v1);
  EXPECT_NEAR(braked->observables.at("roll_distance_m"), slide + roll, 0.01 * (slide + roll));
  EXPECT_NEAR(braked->observables.at("roll_time_s"), t1 + v1 / (5.0 / 7.0 * mu_r * g), 0.02);
  EXPECT_TRUE(braked->static_reached);
}

// Two equal spheres (d 10 mm, 2830 kg/m^3, E 1e7 Pa) collide in free fall: gravity drops
// out of their relative motion. The hysteretic spring loads at Knl = E d / 2 for 1/4 of a
// period of sqrt(m*/Knl), to s_max = vc sqrt(m*/Knl), and unloads at Knl/e^2 for e times
// that; the pair parts at e times its contact speed, and overlaps on, force-free, until
// the plastic overlap s_max (1 - e^2) is undone at that speed.
TEST(ScenarioCatalog, TwoSpheresInFreeFallPartAtTheRestitutionAfterTheHysteresisHalfPeriods) {
  const double d = 0.01, e = 0.3, v0 = 0.5;
  ScenarioRun run;
  run.scenario = "sphere_pair";
  run.model_spec = "normal=hysteretic_linear(restitution=0.3) body=gravity";
  run.parameters = {{"approach_speed_m_s", v0}};
  absl::StatusOr<ScenarioOutcome> outcome = RunScenario(run, {});
  ASSERT_TRUE(outcome.ok()) << outcome.status();
  const double mass = 2830.0 * M_PI / 6.0 * d * d * d, reduced = 0.5 * mass;
  const double knl = 1e7 * d / 2.0;
  const double loading = 0.5 * M_PI * std::sqrt(reduced / knl);
  const double plastic = v0 * std::sqrt(reduced / knl) * (1.0 - e * e);
  EXPECT_NEAR(outcome->observables.at("contact_speed_m_s"), v0, 1e-3 * v0);
  EXPECT_NEAR(outcome->observables.at("pair_restitution"), e, 0.01 * e);
  EXPECT_NEAR(outcome->observables.at("separation_speed_m_s"), e * v0, 0.01 * e * v0);
  EXPECT_NEAR(outcome->observables.at("contact_time_s"), (1.0 + e) * loading + plastic / (e * v0),
              3.0 * outcome->time_step_s);
  EXPECT_TRUE(outcome->static_reached);  // parted
}

// With adhesion_constant the pull F = f m g acts over the last delta = d/2 of gap, in contact
// and on the way out. A constant force is conservative, so only the spring's hysteresis
// changes the energy: the approach gains F delta; loading stores 1/2 Knl s^2 = 1/2 m* vc^2 +
// F s_max; unloading returns e^2 of it, and the pull takes F (s_max + delta) back. Slow, the
// pair is captured.
TEST(ScenarioCatalog, AnAdhesivePairIsPulledInAndLetGoAsTheEnergyBalanceSays) {
  const double d = 0.01, e = 0.3, f = 0.5, g = 9.81, delta = 0.5 * d;
  const double mass = 2830.0 * M_PI / 6.0 * d * d * d, reduced = 0.5 * mass;
  const double knl = 1e7 * d / 2.0, pull = f * mass * g;
  ScenarioRun run;
  run.scenario = "sphere_pair";
  run.model_spec =
      "normal=hysteretic_linear(restitution=0.3) adhesion=adhesion_constant(f=0.5) body=gravity";
  for (const double v0 : {3.0, 2.0}) {
    run.parameters = {{"approach_speed_m_s", v0}};
    absl::StatusOr<ScenarioOutcome> outcome = RunScenario(run, {});
    ASSERT_TRUE(outcome.ok()) << outcome.status();
    const double vc = std::sqrt(v0 * v0 + 2.0 * pull * delta / reduced);
    const double arrival = 0.5 * reduced * vc * vc;
    const double s_max = (pull + std::sqrt(pull * pull + 2.0 * knl * arrival)) / knl;
    const double parting = e * e * (arrival + pull * s_max) - pull * (s_max + delta);
    const double vs = std::sqrt(2.0 * parting / reduced);
    EXPECT_NEAR(outcome->observables.at("contact_speed_m_s"), vc, 2e-3 * vc) << v0;
    EXPECT_NEAR(outcome->observables.at("separation_speed_m_s"), vs, 0.015 * vs) << v0;
  }
  run.parameters = {{"approach_speed_m_s", 0.2}};  // e^2 vc^2 < 4 f g delta: captured
  absl::StatusOr<ScenarioOutcome> slow = RunScenario(run, {});
  ASSERT_TRUE(slow.ok()) << slow.status();
  EXPECT_EQ(slow->observables.at("separation_speed_m_s"), 0.0);
  EXPECT_EQ(slow->observables.at("pair_restitution"), 0.0);
  EXPECT_FALSE(slow->static_reached);
}

TEST(ScenarioCatalog, TheObservablesListedAreThoseARunReports) {
  ScenarioRun run;
  run.scenario = "sphere_drop";
  absl::StatusOr<ScenarioOutcome> outcome = RunScenario(run, {});
  ASSERT_TRUE(outcome.ok()) << outcome.status();
  std::vector<std::string> reported;
  for (const auto& [name, value] : outcome->observables) reported.push_back(name);
  EXPECT_EQ(reported, *ScenarioObservables("sphere_drop"));
  run.scenario = "sphere_roll";
  run.parameters = {{"max_time_s", 0.1}};
  absl::StatusOr<ScenarioOutcome> rolled = RunScenario(run, {});
  ASSERT_TRUE(rolled.ok()) << rolled.status();
  reported.clear();
  for (const auto& [name, value] : rolled->observables) reported.push_back(name);
  EXPECT_EQ(reported, *ScenarioObservables("sphere_roll"));
  run.scenario = "sphere_pair";
  run.parameters = {};
  absl::StatusOr<ScenarioOutcome> collided = RunScenario(run, {});
  ASSERT_TRUE(collided.ok()) << collided.status();
  reported.clear();
  for (const auto& [name, value] : collided->observables) reported.push_back(name);
  EXPECT_EQ(reported, *ScenarioObservables("sphere_pair"));
  const std::vector<std::string> draw_down = *ScenarioObservables("draw_down");
  EXPECT_EQ(draw_down.front(), "internal_friction_angle_deg");
  EXPECT_NE(std::find(draw_down.begin(), draw_down.end(), "repose_angle_deg"), draw_down.end());
  EXPECT_EQ(ScenarioObservables("lifting_cylinder")->front(), "repose_angle_deg");
  EXPECT_FALSE(ScenarioObservables("shearbox").ok());
}

}  // namespace
}  // namespace dem::scenario

namespace dem::scenario {
namespace {

std::vector<std::string> ParameterNames(const std::string& scenario) {
  const absl::StatusOr<std::vector<ScenarioParameter>> params = ScenarioParameters(scenario);
  std::vector<std::string> names;
  for (const ScenarioParameter& p : *params) names.push_back(p.name);
  return names;
}

bool Lists(const std::vector<std::string>& names, const std::string& name) {
  return std::find(names.begin(), names.end(), name) != names.end();
}

TEST(ScenarioCatalog, EachLabTestListsItsOwnApparatusAndOnlyTheCutterHasABelt) {
  const auto cylinder = ParameterNames("lifting_cylinder");
  EXPECT_TRUE(Lists(cylinder, "cylinder_diameter_m"));
  EXPECT_FALSE(Lists(cylinder, "shear_box_length_m"));
  EXPECT_FALSE(Lists(cylinder, "trapdoor_speed_m_s"));
  EXPECT_FALSE(Lists(cylinder, "belt_friction"));
  EXPECT_TRUE(Lists(cylinder, "fill_fraction"));  // shared by the three tests
  const auto draw_down = ParameterNames("draw_down");
  EXPECT_TRUE(Lists(draw_down, "opening_fraction"));
  EXPECT_FALSE(Lists(draw_down, "cylinder_height_m"));
  EXPECT_FALSE(Lists(ParameterNames("sphere_drop"), "belt_friction"));
  EXPECT_TRUE(Lists(ParameterNames("cutter"), "belt_friction"));
}

TEST(ScenarioCatalog, AnotherApparatussParameterIsRefusedNamingItsOwner) {
  ScenarioRun run;
  run.scenario = "shear_box";
  run.parameters = {{"cylinder_diameter_m", 0.1}};
  absl::Status s = ValidateScenarioRun(run);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("cylinder_diameter_m belongs to lifting_cylinder, not to shear_box"),
            std::string::npos)
      << s.message();
  run.parameters = {{"belt_friction", 0.5}};
  s = ValidateScenarioRun(run);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("belt_friction belongs to cutter"), std::string::npos) << s.message();
  run.scenario = "lifting_cylinder";
  run.parameters = {{"cylinder_diameter_m", 0.1}};
  EXPECT_TRUE(ValidateScenarioRun(run).ok());
}

}  // namespace
}  // namespace dem::scenario
