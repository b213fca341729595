// The comparison's figures from hand-made job results: the prediction and its SE over
// the replicates, z against the measurement's uncertainty, chi^2, and the words.
#include "client/loop/compare.h"

#include <gtest/gtest.h>

#include <cmath>

namespace crosscut {
namespace {

using dem::scenario::Measurement;

v1::JobRecord LabJob(double angle, const std::map<std::string, double>& parameters = {},
                     bool flowed = true) {
  v1::JobRecord j;
  j.set_state(v1::DONE);
  j.mutable_spec()->set_scenario("lifting_cylinder");
  for (const auto& [k, v] : parameters) (*j.mutable_spec()->mutable_parameters())[k] = v;
  (*j.mutable_result()->mutable_observables())["repose_angle_deg"] = angle;
  j.mutable_result()->mutable_diagnostics()->set_flowed(flowed);
  j.mutable_result()->set_kernel_version("k1");
  return j;
}

Measurement Repose(double value, double sd, int64_t repeats,
                   const dem::scenario::Condition& condition = {}) {
  Measurement m;
  m.scenario = "lifting_cylinder";
  m.condition = condition;
  m.observable = "repose_angle_deg";
  m.value = value;
  m.sd = sd;
  m.repeats = repeats;
  m.unit = "deg";
  return m;
}

TEST(Compare, ZWeighsTheDifferenceByTheMeasuredUncertaintyOfTheMeanAndTheReplicateSe) {
  v1::JobList jobs;
  for (double a : {30.0, 32.0, 34.0}) *jobs.add_jobs() = LabJob(a);
  const ComparisonReport r = Compare({Repose(28.0, 1.91, 3)}, jobs);
  ASSERT_EQ(r.rows.size(), 1u);
  const RowComparison& row = r.rows[0];
  EXPECT_EQ(row.n, 3);
  EXPECT_DOUBLE_EQ(row.predicted, 32.0);
  EXPECT_NEAR(row.se, 2.0 / std::sqrt(3.0), 1e-12);  // sd 2 over 3 replicates
  const double u = 1.91 / std::sqrt(3.0);
  EXPECT_NEAR(row.z, 4.0 / std::sqrt(u * u + 4.0 / 3.0), 1e-12);
  EXPECT_TRUE(row.flag);
  EXPECT_NEAR(r.chi2, row.z * row.z, 1e-12);
  EXPECT_EQ(r.dof, 1);
  EXPECT_TRUE(r.se_estimated);
  EXPECT_EQ(r.kernel_version, "k1");
  EXPECT_NEAR(r.observables[0].rmse, 4.0, 1e-12);
}

TEST(Compare, WithFewerThanThreeValuesTheSeIsNotEstimatedAndZRestsOnTheMeasurementAlone) {
  v1::JobList jobs;
  *jobs.add_jobs() = LabJob(30.0);
  *jobs.add_jobs() = LabJob(34.0);
  *jobs.add_jobs() = LabJob(50.0, {}, /*flowed=*/false);  // no angle from a bed that did not flow
  const ComparisonReport r = Compare({Repose(29.0, 2.0, 1)}, jobs);
  const RowComparison& row = r.rows[0];
  EXPECT_EQ(row.n, 2);
  EXPECT_EQ(row.runs, 3);
  EXPECT_TRUE(std::isnan(row.se));
  EXPECT_DOUBLE_EQ(row.z, (32.0 - 29.0) / 2.0);
  EXPECT_FALSE(r.se_estimated);
}

TEST(Compare, ARowWithoutAnyValueHasNoZAndStaysOutOfChi2) {
  v1::JobList jobs;
  *jobs.add_jobs() = LabJob(30.0, {{"rolling_friction", 0.3}});
  const ComparisonReport r =
      Compare({Repose(29.0, 1.0, 1), Repose(25.0, 1.0, 1, {{"rolling_friction", 0.3}})}, jobs);
  EXPECT_EQ(r.rows[0].n, 0);
  EXPECT_TRUE(std::isnan(r.rows[0].z));
  EXPECT_EQ(r.dof, 1);
  EXPECT_DOUBLE_EQ(r.chi2, 25.0);
}

TEST(Compare, WordsNameTheWorstRowWithItsDirectionAndATrendTheModelGetsBackwards) {
  v1::JobList jobs;
  for (int k = 0; k < 3; ++k) {
    *jobs.add_jobs() = LabJob(30.0 + 0.1 * k, {{"rolling_friction", 0.3}});
    *jobs.add_jobs() = LabJob(24.0 + 0.1 * k, {{"rolling_friction", 0.9}});
  }
  const ComparisonReport r = Compare({Repose(22.0, 0.5, 1, {{"rolling_friction", 0.3}}),
                                      Repose(31.0, 0.5, 1, {{"rolling_friction", 0.9}})},
                                     jobs);
  const std::vector<std::string> words = WhereItFails(r);
  ASSERT_EQ(words.size(), 3u);
  EXPECT_EQ(words[0].rfind("lifting_cylinder.repose_angle_deg at rolling_friction=0.3: measured "
                           "22 +/- 0.5 deg, predicted 30.1 +/- 0.05774 deg (z = +16.1): the model "
                           "is too high",
                           0),
            0u)
      << words[0];
  EXPECT_EQ(words[2],
            "the trend along rolling_friction is the wrong way round: from rolling_friction=0.3 "
            "to 0.9, lifting_cylinder.repose_angle_deg measured rises by 9 deg, predicted falls "
            "by 6");
}

TEST(Compare, TheDefaultsRowJoinsTheTrendOfARowThatChangesOneParameter) {
  v1::JobList jobs;
  for (int k = 0; k < 3; ++k) {
    *jobs.add_jobs() = LabJob(30.0 + 0.1 * k);
    *jobs.add_jobs() = LabJob(24.0 + 0.1 * k, {{"lift_speed_m_s", 0.4}});
  }
  const ComparisonReport r =
      Compare({Repose(22.0, 0.5, 1), Repose(31.0, 0.5, 1, {{"lift_speed_m_s", 0.4}})}, jobs);
  const std::vector<std::string> words = WhereItFails(r);
  ASSERT_EQ(words.size(), 3u);
  EXPECT_EQ(words[2].rfind("the trend along lift_speed_m_s is the wrong way round: from "
                           "lift_speed_m_s=0.2 to 0.4,",
                           0),
            0u)
      << words[2];
}

TEST(Compare, TheSpecRunsEachConditionOnceInItsOwnScenarioWithPairedSeeds) {
  Measurement cut;
  cut.scenario = "cutter";
  cut.condition = {{"aperture_mm", 15}};
  cut.observable = "extraction_15mm_pct";
  const std::string yaml = PredictionSpecYaml(
      {Repose(29, 1, 1), Repose(28, 1, 1), cut}, "c", "paper", "smoke", 3, 1);
  EXPECT_EQ(yaml,
            "name: \"c\"\nscenario: [lifting_cylinder, cutter]\nscale: smoke\nmodel: \"paper\"\n"
            "replicates: 3\nseeds: {policy: paired, first: 1}\ndesign:\n  kind: list\n  points:\n"
            "    - {scenario: lifting_cylinder}\n    - {scenario: cutter, aperture_mm: 15}\n");
}

TEST(Compare, TheCuttersObservablesComeFromItsTalliesAsPaperEq1AndTable8) {
  dem::scenario::ScenarioOutcome out;
  out.groups = {{15.0, 15.0, 1.98, 5.0, 1.0, 10, 2, std::nullopt},
                {2.5, 2.5, 3.54, 25.0, 9.0, 1000, 300, std::nullopt}};
  // Lot 30 kg, sample 10 kg: the 15 mm group is 1/6 of the lot and 1/10 of the sample.
  EXPECT_NEAR(*dem::scenario::ObservableValue(out, "extraction_15mm_pct"), 60.0, 1e-12);
  EXPECT_NEAR(*dem::scenario::ObservableValue(out, "sample_share_2.5mm_pct"), 90.0, 1e-12);
  const double lot = (5 * 1.98 + 25 * 3.54) / 30, sample = (1 * 1.98 + 9 * 3.54) / 10;
  EXPECT_NEAR(*dem::scenario::ObservableValue(out, "sample_grade_g_t"), sample, 1e-12);
  EXPECT_NEAR(*dem::scenario::ObservableValue(out, "bias_pct"), 100 * (sample / lot - 1), 1e-12);
  EXPECT_FALSE(dem::scenario::ObservableValue(out, "extraction_10mm_pct").has_value());
}

}  // namespace
}  // namespace crosscut
