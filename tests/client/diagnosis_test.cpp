// The diagnosis's statistics on signatures whose responses are known in closed form: the
// hidden candidate is named and its strength recovered, with the textbook SE; a decoy
// needs none; a held-out effect is unexplained; twins are confused, and the measurement
// that separates them is found.
#include "client/loop/diagnosis.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>

namespace crosscut {
namespace {

// A response per row to (strength or absent, knob values).
using Response = std::function<double(size_t row, std::optional<double> s, const std::vector<double>& r)>;

Candidate Added(const std::string& name) {
  return {.name = name, .kind = CandidateKind::kAddedEffect, .effect = name, .parameter = "k",
          .span = {0.0, 2.0}};
}

Signature Simulated(const Candidate& c, const std::vector<RetuneKnob>& knobs, size_t rows,
                    const Response& f, double se = 0.1) {
  Signature sig{c, knobs, SignatureDesign(c, knobs)};
  for (SignaturePoint& p : sig.points) {
    for (size_t i = 0; i < rows; ++i) {
      p.mean.push_back(f(i, p.strength, p.retune));
      p.se.push_back(se);
    }
  }
  return sig;
}

std::vector<DiagnosedRow> Measured(const std::vector<double>& values, double u) {
  std::vector<DiagnosedRow> rows;
  for (size_t i = 0; i < values.size(); ++i)
    rows.push_back({"row " + std::to_string(i + 1), values[i], u, true});
  return rows;
}

// Six rows; the knob (a friction) lifts every row by 2 per unit; "alpha" lifts rows 1-3
// by 3 per unit of strength, "beta" rows 4-6 by 4 per unit (both vanish when absent).
const std::vector<RetuneKnob> kKnobs = {
    {.role = "sliding_friction", .effect = "coulomb_spring", .parameter = "mu_s", .value = 0.6,
     .step = 0.11, .limits = {0.1, 1.2}}};
double Base(size_t i, const std::vector<double>& r) { return 10.0 + i + 2.0 * (r[0] - 0.6); }
double Alpha(size_t i, std::optional<double> s, const std::vector<double>& r) {
  return Base(i, r) + (s && i < 3 ? 3.0 * *s : 0.0);
}
double Beta(size_t i, std::optional<double> s, const std::vector<double>& r) {
  return Base(i, r) + (s && i >= 3 ? 4.0 * *s : 0.0);
}

std::vector<double> Truth(const Response& f, std::optional<double> s, double mu_s) {
  std::vector<double> y;
  for (size_t i = 0; i < 6; ++i) y.push_back(f(i, s, {mu_s}));
  return y;
}

TEST(Diagnosis, TheHiddenCandidateIsNamedAndItsStrengthAndTheRetunedKnobRecovered) {
  const std::vector<Signature> sigs = {Simulated(Added("alpha"), kKnobs, 6, Alpha),
                                       Simulated(Added("beta"), kKnobs, 6, Beta)};
  // alpha at 0.8 with mu_s moved to 0.7, measured exactly, u = 0.3.
  absl::StatusOr<Diagnosis> d = Diagnose(Measured(Truth(Alpha, 0.8, 0.7), 0.3), sigs);
  ASSERT_TRUE(d.ok()) << d.status();
  EXPECT_EQ(d->verdict, Verdict::kEffect);
  ASSERT_EQ(d->candidates.size(), 2u);
  const CandidateFit& best = d->candidates[0];
  EXPECT_EQ(best.name, "alpha");
  EXPECT_NEAR(best.strength, 0.8, 1e-6);
  EXPECT_NEAR(best.retune[0], 0.7, 1e-6);
  EXPECT_NEAR(best.chi2, 0.0, 1e-9);
  EXPECT_TRUE(best.significant);
  EXPECT_LT(best.lr_p, d->alpha);
  EXPECT_FALSE(d->candidates[1].significant && d->candidates[1].fit_p > 1e-3);
  EXPECT_NE(best.explains.find("raises row 1"), std::string::npos) << best.explains;
  EXPECT_EQ(d->rows, 6);
  EXPECT_EQ(best.dof, 4);  // 6 rows - the strength - the knob
}

TEST(Diagnosis, TheStrengthSeIsTheTextbookOneForALinearResponse) {
  // No knob; rows respond y_i = 5 + g_i s; SE(s) = 1 / sqrt(sum g_i^2 / sigma_i^2).
  const std::vector<double> g = {1.0, 2.0, 0.5, 0.0};
  const Response f = [&](size_t i, std::optional<double> s, const std::vector<double>&) {
    return 5.0 + (s ? g[i] * *s : 0.0);
  };
  const double u = 0.2, se = 0.1;
  std::vector<double> y;
  for (double gi : g) y.push_back(5.0 + gi * 1.1);
  absl::StatusOr<Diagnosis> d = Diagnose(Measured(y, u), {Simulated(Added("alpha"), {}, 4, f, se)});
  ASSERT_TRUE(d.ok()) << d.status();
  double info = 0.0;
  for (double gi : g) info += gi * gi / (u * u + se * se);
  EXPECT_NEAR(d->candidates[0].strength, 1.1, 1e-6);
  EXPECT_NEAR(d->candidates[0].strength_se, 1.0 / std::sqrt(info), 1e-3);
}

TEST(Diagnosis, ADecoyMeasuredAtTheModelNeedsNoEffect) {
  const std::vector<Signature> sigs = {Simulated(Added("alpha"), kKnobs, 6, Alpha),
                                       Simulated(Added("beta"), kKnobs, 6, Beta)};
  std::vector<double> y = Truth(Alpha, std::nullopt, 0.6);
  const double noise[6] = {0.2, -0.3, 0.1, 0.25, -0.1, -0.2};  // within u = 0.3
  for (size_t i = 0; i < 6; ++i) y[i] += noise[i];
  absl::StatusOr<Diagnosis> d = Diagnose(Measured(y, 0.3), sigs);
  ASSERT_TRUE(d.ok()) << d.status();
  EXPECT_EQ(d->verdict, Verdict::kNoneNeeded);
  // A re-tune alone (mu_s 0.8: every row up by 0.4, 1.8 steps) is no effect either.
  absl::StatusOr<Diagnosis> retuned = Diagnose(Measured(Truth(Alpha, std::nullopt, 0.8), 0.1), sigs);
  ASSERT_TRUE(retuned.ok()) << retuned.status();
  EXPECT_EQ(retuned->verdict, Verdict::kNoneNeeded);
  EXPECT_GT(retuned->chi2_before, 40.0);  // 6 x (0.4 / sqrt(0.1^2 + 0.1^2))^2 = 48
  EXPECT_NEAR(retuned->nested_retune[0], 0.8, 1e-6);
}

TEST(Diagnosis, WithTheHiddenEffectHeldOutTheResidualsAreUnexplainedAndDescribed) {
  // The truth is alpha; only beta is offered. Beta cannot lift rows 1-3, and the re-tune,
  // two steps at most, lifts every row by 0.44 at most.
  absl::StatusOr<Diagnosis> d = Diagnose(Measured(Truth(Alpha, 1.5, 0.6), 0.3),
                                         {Simulated(Added("beta"), kKnobs, 6, Beta)});
  ASSERT_TRUE(d.ok()) << d.status();
  EXPECT_EQ(d->verdict, Verdict::kUnexplained);
  for (const char* row : {"row 1 too low", "row 2 too low", "row 3 too low"})
    EXPECT_NE(d->pattern.find(row), std::string::npos) << d->pattern;
  EXPECT_EQ(d->pattern.find("row 4"), std::string::npos) << d->pattern;
}

TEST(Diagnosis, TwinSignaturesAreConfusedAndTheUnmeasuredRowThatSeparatesThemIsNamed) {
  // "gamma" moves the six measured rows as alpha does but a seventh, unmeasured row
  // (another observable at a measured condition) in the opposite direction.
  const Response alpha7 = [](size_t i, std::optional<double> s, const std::vector<double>& r) {
    return i < 6 ? Alpha(i, s, r) : 20.0 + (s ? 2.0 * *s : 0.0);
  };
  const Response gamma7 = [](size_t i, std::optional<double> s, const std::vector<double>& r) {
    return i < 6 ? Alpha(i, s, r) : 20.0 - (s ? 2.0 * *s : 0.0);
  };
  std::vector<DiagnosedRow> rows = Measured(Truth(Alpha, 1.0, 0.6), 0.3);
  rows.push_back({"row 7", 0.0, 0.3, false});
  absl::StatusOr<Diagnosis> d = Diagnose(rows, {Simulated(Added("alpha"), kKnobs, 7, alpha7),
                                                Simulated(Added("gamma"), kKnobs, 7, gamma7)});
  ASSERT_TRUE(d.ok()) << d.status();
  EXPECT_EQ(d->verdict, Verdict::kEffect);
  EXPECT_EQ(d->candidates[0].confused_with, std::vector<std::string>{d->candidates[1].name});
  EXPECT_EQ(d->next_measurement.rfind("row 7:", 0), 0u) << d->next_measurement;
  EXPECT_EQ(d->rows, 6);  // the unmeasured row counts in no chi^2
}

TEST(Diagnosis, RunsAtTheBestFitReplaceTheSurrogatesFiguresAndTheVerdictFollowsThem) {
  const std::vector<Signature> sigs = {Simulated(Added("alpha"), kKnobs, 6, Alpha),
                                       Simulated(Added("beta"), kKnobs, 6, Beta)};
  const std::vector<DiagnosedRow> rows = Measured(Truth(Alpha, 0.8, 0.6), 0.3);
  absl::StatusOr<Diagnosis> d = Diagnose(rows, sigs);
  ASSERT_TRUE(d.ok()) << d.status();
  ASSERT_EQ(d->verdict, Verdict::kEffect);
  // The runs at alpha's best fit miss rows 1-3 by 2 (the surrogate was wrong there): what
  // is left is no noise, and the verdict turns.
  std::vector<double> runs = Truth(Alpha, 0.8, 0.6);
  for (size_t i = 0; i < 3; ++i) runs[i] += 2.0;
  ASSERT_TRUE(Reassess(*d, rows, {{"alpha", runs}}).ok());
  const CandidateFit& alpha = d->candidates[0].name == "alpha" ? d->candidates[0] : d->candidates[1];
  EXPECT_TRUE(alpha.verified);
  const double sigma2 = 0.3 * 0.3 + 0.1 * 0.1;
  EXPECT_NEAR(alpha.chi2, 3 * 4.0 / sigma2, 1e-9);
  EXPECT_EQ(d->verdict, Verdict::kUnexplained);
  // Runs that agree with the measurements bring it back.
  ASSERT_TRUE(Reassess(*d, rows, {{"alpha", Truth(Alpha, 0.8, 0.6)}}).ok());
  EXPECT_EQ(d->verdict, Verdict::kEffect);
  EXPECT_EQ(d->candidates[0].name, "alpha");
  EXPECT_FALSE(Reassess(*d, rows, {{"alpha", {1.0}}}).ok());  // not one value per row
}

TEST(Diagnosis, ASignatureThatDoesNotCoverItsDesignIsRefused) {
  Signature sig = Simulated(Added("alpha"), kKnobs, 6, Alpha);
  sig.points.pop_back();
  EXPECT_FALSE(Diagnose(Measured(Truth(Alpha, 1.0, 0.6), 0.3), {sig}).ok());
  sig = Simulated(Added("alpha"), kKnobs, 6, Alpha);
  sig.points[3].mean[2] = std::nan("");
  absl::StatusOr<Diagnosis> d = Diagnose(Measured(Truth(Alpha, 1.0, 0.6), 0.3), {sig});
  ASSERT_FALSE(d.ok());
  EXPECT_NE(d.status().message().find("signature point 4 gave no value for row 3"),
            std::string::npos)
      << d.status();
}

}  // namespace
}  // namespace crosscut
