// The calibration's pure math: the paper's Table 6 desirabilities from its Eqs. 2-5,
// the global optimiser against a dense grid, least squares against known coefficients
// and the textbook standard errors, lack of fit, designs, distribution tails.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <random>

#include "client/analysis/design.h"
#include "client/analysis/desirability.h"
#include "client/analysis/equations.h"
#include "client/analysis/regression.h"
#include "client/analysis/statistics.h"

#ifndef CROSSCUT_SOURCE_DIR
#define CROSSCUT_SOURCE_DIR "."
#endif

namespace crosscut::analysis {
namespace {

CalibrationProblem Paper() {
  absl::StatusOr<CalibrationProblem> p =
      LoadCalibrationProblem(std::string(CROSSCUT_SOURCE_DIR) + "/data/calibration/paper.yaml");
  EXPECT_TRUE(p.ok()) << p.status();
  return *p;
}

TEST(Statistics, TailsMatchTabulatedQuantiles) {
  EXPECT_NEAR(StudentTwoSidedP(2.228, 10), 0.05, 2e-4);  // t(0.975, 10) = 2.228
  EXPECT_NEAR(StudentTwoSidedP(12.706, 1), 0.05, 2e-4);  // t(0.975, 1) = 12.706
  EXPECT_NEAR(StudentTwoSidedP(0.0, 5), 1.0, 1e-12);
  EXPECT_NEAR(FisherUpperP(3.708, 3, 10), 0.05, 2e-4);  // F(0.95; 3, 10) = 3.708
  EXPECT_NEAR(FisherUpperP(4.965, 1, 10), 0.05, 2e-4);  // F(0.95; 1, 10) = 4.965
  EXPECT_NEAR(RegularizedIncompleteBeta(2, 3, 0.4), 0.5248, 1e-4);
}

TEST(Statistics, ChiSquaredTailsAndQuantilesMatchTabulatedValues) {
  EXPECT_NEAR(ChiSquaredUpperP(3.841, 1), 0.05, 1e-4);    // chi2(0.95; 1) = 3.841
  EXPECT_NEAR(ChiSquaredUpperP(18.307, 10), 0.05, 1e-4);  // chi2(0.95; 10) = 18.307
  EXPECT_NEAR(ChiSquaredUpperP(3.940, 10), 0.95, 1e-4);   // chi2(0.05; 10) = 3.940
  EXPECT_NEAR(ChiSquaredUpperP(9.210, 2), 0.01, 1e-4);    // chi2(0.99; 2) = 9.210
  EXPECT_NEAR(ChiSquaredUpperP(46.979, 30), 0.025, 1e-4);  // chi2(0.975; 30) = 46.979
  EXPECT_NEAR(RegularizedUpperGamma(1.0, 2.5), std::exp(-2.5), 1e-14);  // Q(1, x) = e^-x
  EXPECT_NEAR(ChiSquaredQuantile(0.95, 1), 3.841, 1e-3);
  EXPECT_NEAR(ChiSquaredQuantile(0.025, 30), 16.791, 1e-3);  // chi2(0.025; 30) = 16.791
  EXPECT_NEAR(ChiSquaredQuantile(0.999, 4), 18.467, 1e-3);
}

TEST(Desirability, PapersTable6SolutionsScoreItsCompositeDesirability) {
  const CalibrationProblem paper = Paper();
  ASSERT_EQ(paper.responses.size(), 4u);
  const Predictor predict = paper.Predict();
  // Table 6: (rolling, sliding, attractive) -> D.
  const std::vector<std::pair<std::vector<double>, double>> table6 = {
      {{0.89, 0.61, 0.72}, 0.79}, {{0.69, 0.90, 0.58}, 0.78}, {{0.62, 0.90, 0.60}, 0.76}};
  for (const auto& [x, d] : table6) {
    const double ours = CompositeDesirability(paper.Goals(), predict(x));
    EXPECT_NEAR(ours, d, 0.01) << x[0] << " " << x[1] << " " << x[2];
  }
}

TEST(Desirability, TheOptimiserFindsTheMaximumOfADenseGrid) {
  const CalibrationProblem paper = Paper();
  const Predictor predict = paper.Predict();
  const std::vector<Goal> goals = paper.Goals();
  double grid_best = 0.0;
  const int n = 101;
  for (int a = 0; a < n; ++a) {
    for (int b = 0; b < n; ++b) {
      for (int c = 0; c < n; ++c) {
        const std::vector<double> x = {0.1 + 0.8 * a / (n - 1), 0.1 + 0.8 * b / (n - 1),
                                       0.5 + 0.5 * c / (n - 1)};
        grid_best = std::max(grid_best, CompositeDesirability(goals, predict(x)));
      }
    }
  }
  absl::StatusOr<std::vector<Solution>> solutions =
      MaximiseDesirability(predict, paper.Ranges(), goals, OptimizeOptions{});
  ASSERT_TRUE(solutions.ok()) << solutions.status();
  ASSERT_EQ(solutions->size(), 3u);
  EXPECT_GE((*solutions)[0].composite, grid_best - 1e-9);
  EXPECT_LE((*solutions)[0].composite, grid_best + 2e-3);  // a grid of 0.008 steps is close
  EXPECT_GE((*solutions)[0].composite, (*solutions)[1].composite);
  EXPECT_GE((*solutions)[1].composite, (*solutions)[2].composite);
  // The paper's Minitab search stopped at D = 0.79 (its Solution 1); the box holds more.
  EXPECT_GT((*solutions)[0].composite, 0.80);
}

TEST(Desirability, BadGoalsAreRefusedByName) {
  EXPECT_NE(ValidateGoal({"repose", 30, 29, 34}).message().find("low=30, target=29"),
            std::string::npos);
  Goal g{"repose", 12, 29, 34};
  g.importance = 0;
  EXPECT_NE(ValidateGoal(g).message().find("importance=0"), std::string::npos);
}

// The paper's model form on its 2^3 design in two replicates, plus centre points.
std::vector<std::vector<double>> PaperDesign(int centre_points) {
  DesignOptions o;
  o.centre_points = centre_points;
  absl::StatusOr<std::vector<std::vector<double>>> once =
      MakeDesign({{"A", 0.1, 0.9}, {"B", 0.1, 0.9}, {"C", 0.5, 1.0}}, o);
  std::vector<std::vector<double>> runs = *once;
  runs.insert(runs.end(), once->begin(), once->end());
  return runs;
}

TEST(LeastSquares, RecoversKnownCoefficientsExactlyFromNoiseFreeData) {
  const CalibrationProblem paper = Paper();
  const Polynomial& eq2 = paper.responses[0].equation;
  const std::vector<std::vector<double>> runs = PaperDesign(2);
  std::vector<double> y;
  for (const auto& x : runs) y.push_back(eq2.Evaluate(x));
  const std::vector<std::string> symbols = {"A", "B", "C"};
  absl::StatusOr<Fit> fit = FitLeastSquares(runs, y, FullInteractionModel(3), symbols);
  ASSERT_TRUE(fit.ok()) << fit.status();
  ASSERT_EQ(fit->coefficients.size(), 8u);
  for (size_t t = 0; t < 8; ++t) {
    EXPECT_NEAR(fit->coefficients[t].value, eq2.coefficients[t], 1e-9) << fit->coefficients[t].term;
  }
  EXPECT_NEAR(fit->r_squared, 1.0, 1e-12);
  EXPECT_EQ(fit->coefficients[7].term, "A*B*C");
}

// A 2^3 design coded +-1 is orthogonal: every coefficient's standard error is
// sigma / sqrt(n). Over many noisy data sets the reported SEs average to that, and the
// coefficients scatter by it.
TEST(LeastSquares, StandardErrorsOnNoisyDataMatchTheTextbookAndTheScatter) {
  DesignOptions o;
  std::vector<std::vector<double>> runs;
  for (int rep = 0; rep < 3; ++rep) {
    auto once = *MakeDesign({{"A", -1, 1}, {"B", -1, 1}, {"C", -1, 1}}, o);
    runs.insert(runs.end(), once.begin(), once.end());
  }
  const double sigma = 0.5;
  const int n = static_cast<int>(runs.size());  // 24
  const std::vector<Term> terms = FullInteractionModel(3);
  std::mt19937_64 rng(7);
  std::normal_distribution<double> noise(0.0, sigma);
  const int trials = 4000;
  std::vector<double> mean_se(8, 0.0), sum(8, 0.0), sum2(8, 0.0);
  int lof_rejections = 0;
  for (int trial = 0; trial < trials; ++trial) {
    std::vector<double> y;
    for (const auto& x : runs) y.push_back(10 + 2 * x[0] - x[1] + 0.5 * x[0] * x[2] + noise(rng));
    Fit fit = *FitLeastSquares(runs, y, terms, {"A", "B", "C"});
    for (int t = 0; t < 8; ++t) {
      mean_se[t] += fit.coefficients[t].standard_error / trials;
      sum[t] += fit.coefficients[t].value;
      sum2[t] += fit.coefficients[t].value * fit.coefficients[t].value;
    }
    lof_rejections += fit.lack_of_fit_dof > 0 && fit.lack_of_fit_p < 0.05;
  }
  const double textbook = sigma / std::sqrt(double(n));
  for (int t = 0; t < 8; ++t) {
    const double scatter = std::sqrt(sum2[t] / trials - (sum[t] / trials) * (sum[t] / trials));
    EXPECT_NEAR(mean_se[t], textbook, 0.03 * textbook) << t;  // E[s] = c4 sigma, c4(16 dof) = 0.984
    EXPECT_NEAR(scatter, textbook, 0.04 * textbook) << t;
  }
  EXPECT_NEAR(sum[1] / trials, 2.0, 0.01);
  EXPECT_EQ(lof_rejections, 0);  // saturated on 8 points: no lack-of-fit test to reject
}

TEST(LeastSquares, LackOfFitFlagsAMissingTermAndPassesACorrectModel) {
  DesignOptions o;
  o.centre_points = 4;
  std::vector<std::vector<double>> runs;
  for (int rep = 0; rep < 2; ++rep) {
    auto once = *MakeDesign({{"A", -1, 1}, {"B", -1, 1}}, o);
    runs.insert(runs.end(), once.begin(), once.end());
  }
  std::mt19937_64 rng(3);
  std::normal_distribution<double> noise(0.0, 0.1);
  std::vector<double> curved, straight;
  for (const auto& x : runs) {
    const double e = noise(rng);
    curved.push_back(1 + x[0] + 2 * (1 - x[0] * x[0]) + e);  // curvature the model lacks
    straight.push_back(1 + x[0] + 0.5 * x[1] + e);
  }
  const std::vector<Term> terms = FullInteractionModel(2);
  Fit bad = *FitLeastSquares(runs, curved, terms, {"A", "B"});
  Fit good = *FitLeastSquares(runs, straight, terms, {"A", "B"});
  EXPECT_EQ(bad.distinct_points, 5);
  EXPECT_EQ(bad.lack_of_fit_dof, 1);
  EXPECT_EQ(bad.pure_error_dof, 11);  // 16 runs at 5 distinct points
  EXPECT_LT(bad.lack_of_fit_p, 1e-6);
  EXPECT_GT(good.lack_of_fit_p, 0.01);
}

TEST(LeastSquares, ASquareTermFitsCurvatureWithCentrePointsAndIsAliasedWithoutThem) {
  DesignOptions with_centre;
  with_centre.centre_points = 2;
  const auto three_levels = *MakeDesign({{"A", 0.1, 0.5}, {"B", 0.2, 0.8}}, with_centre);
  const auto two_levels = *MakeDesign({{"A", 0.1, 0.5}, {"B", 0.2, 0.8}}, DesignOptions{});
  auto truth = [](const std::vector<double>& x) {
    return 3.0 + 80.0 * x[0] - 90.0 * x[0] * x[0] + 5.0 * x[1];
  };
  const std::vector<std::string> symbols = {"A", "B"};
  const auto terms = *ParseModelForm("A + A*A + B", symbols);
  ASSERT_EQ(terms.size(), 4u);
  EXPECT_EQ(terms[2].Name(symbols), "A*A");
  std::vector<double> y3, y2;
  for (const auto& x : three_levels) y3.push_back(truth(x));
  for (const auto& x : two_levels) y2.push_back(truth(x));
  Fit curved = *FitLeastSquares(three_levels, y3, terms, symbols);
  EXPECT_NEAR(curved.coefficients[0].value, 3.0, 1e-9);
  EXPECT_NEAR(curved.coefficients[1].value, 80.0, 1e-8);
  EXPECT_NEAR(curved.coefficients[2].value, -90.0, 1e-8);
  EXPECT_NEAR(curved.coefficients[3].value, 5.0, 1e-9);
  EXPECT_TRUE(curved.warnings.empty());
  // Two levels of A: A*A is a linear combination of 1 and A there.
  Fit flat = *FitLeastSquares(two_levels, y2, terms, symbols);
  EXPECT_FALSE(flat.coefficients[2].estimable);
  bool warned = false;
  for (const std::string& w : flat.warnings)
    warned = warned || w.find("term A*A cannot be estimated") != std::string::npos;
  EXPECT_TRUE(warned);
}

TEST(LeastSquares, AnAliasedTermIsWarnedAndATooSmallDesignRefused) {
  DesignOptions o;
  o.kind = DesignKind::kFractionalFactorial;
  o.fraction = 1;  // 2^(3-1): C = AB
  auto runs = *MakeDesign({{"A", -1, 1}, {"B", -1, 1}, {"C", -1, 1}}, o);
  ASSERT_EQ(runs.size(), 4u);
  for (const auto& x : runs) EXPECT_EQ(x[2], x[0] * x[1]);
  std::vector<double> y;
  for (const auto& x : runs) y.push_back(1 + x[0] + x[2]);
  auto terms = *ParseModelForm("A + C + A*B", {"A", "B", "C"});
  Fit fit = *FitLeastSquares(runs, y, terms, {"A", "B", "C"});
  bool warned = false;
  for (const std::string& w : fit.warnings)
    warned = warned || w.find("term A*B cannot be estimated") != std::string::npos;
  EXPECT_TRUE(warned);
  EXPECT_FALSE(fit.coefficients[3].estimable);
  EXPECT_NEAR(fit.coefficients[2].value, 1.0, 1e-12);  // C, estimated in A*B's place
  absl::StatusOr<Fit> too_small =
      FitLeastSquares(runs, y, FullInteractionModel(3), {"A", "B", "C"});
  EXPECT_NE(too_small.status().message().find("cannot estimate 8 terms"), std::string::npos);
  EXPECT_NE(ParseModelForm("A + D", {"A", "B"}).status().message().find("'D'"), std::string::npos);
}

TEST(Designs, LatinHypercubeHasOneRunPerStratumOfEveryFactor) {
  DesignOptions o;
  o.kind = DesignKind::kLatinHypercube;
  o.samples = 20;
  auto runs = *MakeDesign({{"A", 0, 1}, {"B", 10, 20}}, o);
  for (int f = 0; f < 2; ++f) {
    std::vector<int> count(20, 0);
    for (const auto& x : runs) ++count[static_cast<int>(f == 0 ? x[0] * 20 : (x[1] - 10) * 2)];
    for (int c : count) EXPECT_EQ(c, 1);
  }
  EXPECT_EQ(MakeDesign({{"A", 1, 0}}, DesignOptions{})
                    .status()
                    .message()
                    .find("low=1 must be below high=0") != std::string::npos,
            true);
}

TEST(Equations, BadFilesAreRefusedWithTheField) {
  EXPECT_NE(ParseCalibrationProblem("factors: []").status().message().find("factors"),
            std::string::npos);
  const std::string bad_symbol = R"(
factors: [{name: rolling_friction, symbol: A, low: 0.1, high: 0.9}]
responses: [{name: r, equation: "1 + 2*Q", low: 0, target: 1, high: 2}]
)";
  EXPECT_NE(ParseCalibrationProblem(bad_symbol).status().message().find("'Q' is no factor symbol"),
            std::string::npos);
  const std::string bad_goal = R"(
factors: [{name: rolling_friction, symbol: A, low: 0.1, high: 0.9}]
responses: [{name: r, equation: "1 + 2*A", low: 5, target: 1, high: 2}]
)";
  EXPECT_NE(ParseCalibrationProblem(bad_goal).status().message().find("responses[0]"),
            std::string::npos);
}

// The equations and goals files' errors read `file:line: path=value must be rule`, the
// file being the one given to Load*.
std::string WrittenFile(const std::string& name, const std::string& text) {
  const std::string path = testing::TempDir() + name;
  std::ofstream(path) << text;
  return path;
}

TEST(EquationsFile, NamesTheFileLineAndFieldOfABadValue) {
  const std::string path = WrittenFile("bad_equations.yaml", R"(factors:
  - {name: rolling_friction, symbol: A, low: 0.1, high: 0.9}
  - {name: sliding_friction, symbol: B, low: 0.9, high: 0.1}
responses:
  - {name: r, equation: "1 + 2*A", low: 0, target: 1, high: 2}
)");
  EXPECT_EQ(std::string(LoadCalibrationProblem(path).status().message()),
            path + ":3: factors[1].high=0.1 must be > factors[1].low=0.9");
  const std::string symbol = WrittenFile("bad_symbol.yaml", R"(factors:
  - {name: rolling_friction, symbol: A, low: 0.1, high: 0.9}
responses:
  - name: r
    equation: "1 + 2*Q"
    low: 0
    target: 1
    high: 2
)");
  EXPECT_EQ(std::string(LoadCalibrationProblem(symbol).status().message()),
            symbol +
                ":5: responses[0].equation=1 + 2*Q must be a polynomial in A: 'Q' is no "
                "factor symbol at character 7");
  EXPECT_EQ(std::string(ParseCalibrationProblem(
                            "factors: [{name: a, symbol: A, low: 0, high: one}]\n", "cal.yaml")
                            .status()
                            .message()),
            "cal.yaml:1: factors[0].high=one must be a number");
}

TEST(GoalsFile, NamesTheFileLineAndFieldOfABadValue) {
  const std::string path = WrittenFile("bad_goals.yaml", R"(responses:
  - {name: lifting_cylinder.repose_angle_deg, low: 17.98, target: 27.98, high: 37.98}
  - name: shear_box.internal_friction_angle_deg
    low: 30
    target: 29
    high: 34
    importance: 20
)");
  EXPECT_EQ(std::string(LoadGoals(path).status().message()),
            path + ":7: responses[1].importance=20 must be in [0.1, 10]");
  const std::string order = WrittenFile("unordered_goals.yaml", R"(responses:
  - name: shear_box.internal_friction_angle_deg
    low: 30
    target: 29
    high: 34
)");
  EXPECT_EQ(std::string(LoadGoals(order).status().message()),
            order +
                ":4: responses[0].target=29 must be > responses[0].low=30 (low < target < "
                "high)");
  EXPECT_EQ(std::string(ParseGoals("responses:\n  - {low: 1, target: 2, high: 3}\n", "goals.yaml")
                            .status()
                            .message()),
            "goals.yaml:2: responses[0].name: required (text)");
  // A goal for a response the sweep being fitted does not produce.
  EXPECT_EQ(std::string(ParseGoals("responses:\n  - {name: repose_angel, low: 1, target: 2, "
                                   "high: 3}\n",
                                   "goals.yaml", {"repose_angle", "friction_angle"})
                            .status()
                            .message()),
            "goals.yaml:2: responses[0].name=repose_angel must be one of repose_angle, "
            "friction_angle; did you mean 'repose_angle'?");
}

}  // namespace
}  // namespace crosscut::analysis
