// The report's SVG charts and the cutter sweep's page, from hand-made data: what a browser
// test counts (figure ids, series, points) is right before any browser sees it.
#include <gtest/gtest.h>

#include <regex>
#include <tuple>

#include "client/analysis/equations.h"
#include "client/report/calibration_report.h"
#include "client/report/loop_report.h"
#include "client/report/svg_plot.h"
#include "client/report/sweep_report.h"

namespace crosscut::report {
namespace {

size_t Count(const std::string& text, const std::string& what) {
  size_t n = 0;
  for (size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

void ExpectTicks(const std::vector<double>& got, const std::vector<double>& want) {
  ASSERT_EQ(got.size(), want.size());
  for (size_t i = 0; i < got.size(); ++i) EXPECT_NEAR(got[i], want[i], 1e-12) << i;
}

// Steps of 1, 2 or 5 x 10^k, the first at least (hi - lo) / target.
TEST(ReportCharts, TicksAreRoundNumbersCoveringTheRange) {
  ExpectTicks(NiceTicks(0.0, 1.0, 5), {0.0, 0.2, 0.4, 0.6, 0.8, 1.0});
  ExpectTicks(NiceTicks(13.0, 87.0, 6), {20, 40, 60, 80});  // raw step 12.3: 20
  ExpectTicks(NiceTicks(-3.0, 4.2, 4), {-2, 0, 2, 4});
  ExpectTicks(NiceTicks(0.051, 0.0549, 4), {0.051, 0.052, 0.053, 0.054});
  EXPECT_TRUE(NiceTicks(1.0, 1.0).empty());
}

TEST(ReportCharts, TextIsEscapedSoThatNoLabelBreaksThePage) {
  EXPECT_EQ(EscapeXml("a<b & \"c\" 'd'>"), "a&lt;b &amp; &quot;c&quot; &#39;d&#39;&gt;");
}

TEST(ReportCharts, ALineChartNamesItsFigureAndCountsItsSeriesPointsBarsAndFlags) {
  LineChart chart;
  chart.id = "fig-extraction-aperture_mm";
  chart.x_label = "aperture (mm)";
  chart.y_label = "extraction (%)";
  chart.series = {{"2.5 mm", {{15, 100, 3.0}, {30, 98, 2.0}, {60, 101}}},
                  {"15 mm", {{15, 40, 10.0, "obstructed in 1 of 2 runs"}, {30, std::nan("")}, {60, 95}}}};
  chart.bands = {{45, INFINITY, "Gy: aperture >= 3 d_max (45 mm)"}};
  chart.y_lines = {100};
  const std::string svg = RenderLineChart(chart);
  EXPECT_NE(svg.find(R"(<figure id="fig-extraction-aperture_mm">)"), std::string::npos);
  EXPECT_NE(svg.find(R"(data-series="2.5 mm" data-points="3")"), std::string::npos);
  // A point without a value is not drawn, and not counted.
  EXPECT_NE(svg.find(R"(data-series="15 mm" data-points="2")"), std::string::npos);
  EXPECT_EQ(Count(svg, "class=\"error-bar\""), 3u);
  EXPECT_EQ(Count(svg, "class=\"flagged\""), 1u);
  EXPECT_EQ(Count(svg, "class=\"band\""), 1u);
  EXPECT_NE(svg.find("Gy: aperture &gt;= 3 d_max (45 mm)"), std::string::npos);
  EXPECT_NE(svg.find("flagged run"), std::string::npos);  // in the legend
}

SweepData TwoApertures() {
  SweepData s;
  s.status.set_sweep_id(7);
  s.status.set_name("two apertures");
  s.status.set_scenario("cutter");
  s.status.set_scale("smoke");
  for (const char* level : {"15", "60"}) {
    for (double d : {2.5, 15.0}) {
      v1::ExtractionCell* c = s.extraction.add_cells();
      c->set_parameter("aperture_mm");
      c->set_level(level);
      c->set_diameter_mm(d);
      c->set_mean_pct(d > 10 && std::string(level) == "15" ? 43.0 : 99.0);
      c->set_sd_pct(5.0);
      c->set_n(2);
      v1::DelimitationCell* dl = s.delimitation.add_cells();
      dl->set_parameter("aperture_mm");
      dl->set_level(level);
      dl->set_diameter_mm(d);
      dl->set_delimitation_pct(90.0);
      dl->set_retention_pct(95.0);
    }
    v1::BiasRow* b = s.bias.add_rows();
    b->set_parameter("aperture_mm");
    b->set_level(level);
    b->set_bias_mean_pct(-2.0);
    b->set_bias_sd_pct(1.0);
    b->set_n(2);
    v1::JobRecord* j = s.jobs.add_jobs();
    j->set_parameter("aperture_mm");
    j->set_level(level);
    j->set_state(v1::DONE);
    j->mutable_spec()->set_seed(1);
    j->mutable_result()->set_kernel_version("0.1.0+test");
    j->mutable_result()->mutable_diagnostics()->set_obstructed(std::string(level) == "15");
  }
  return s;
}

TEST(CutterReport, DrawsExtractionBiasAndDelimitationPerParameterWithGyShadedAndObstructionRinged) {
  const std::string html = CutterSweepHtml(TwoApertures());
  for (const char* id : {"fig-extraction-aperture_mm", "fig-bias-aperture_mm", "fig-delimitation-aperture_mm"})
    EXPECT_NE(html.find(std::string("<figure id=\"") + id + "\">"), std::string::npos) << id;
  EXPECT_EQ(Count(html, "data-points=\"2\""), 5u);  // 2 groups x 2 charts, and the bias
  // d_max is the largest group: the rule's region starts at 3 x 15 mm.
  EXPECT_NE(html.find("Gy: aperture &gt;= 3 d_max (45 mm)"), std::string::npos);
  // The 15 mm level's runs were obstructed: both groups' points there are ringed.
  EXPECT_EQ(Count(html, "class=\"flagged\""), 2u);
  EXPECT_NE(html.find("obstructed in 1 of 1 runs"), std::string::npos);
  EXPECT_NE(html.find("0.1.0+test"), std::string::npos);  // provenance: the kernel
  EXPECT_EQ(html.find("<script"), std::string::npos);
  EXPECT_FALSE(std::regex_search(html, std::regex(R"((src|href)=)")));
}

// Each level's run kept its mouth counts: 100 of 100 fine particles (10 kg fed) kept, and
// of the 10 coarse ones heading in (1 kg fed) 5 at A 15 mm, all 10 at 60 mm. At 15 mm the
// ideal increment's capture is (10 x 1 + 1 x 0.5) / 11, so the coarse group reads
// 100 x 0.5 / (10.5 / 11) = 52.4 % and the fine one 104.8 %.
TEST(CutterReport, DrawsEquationOneWithoutTheFseWhereTheRunsKeptTheirMouthCounts) {
  SweepData s = TwoApertures();
  EXPECT_EQ(CutterSweepHtml(s).find("fig-fse-free"), std::string::npos);  // none kept: none drawn
  for (v1::JobRecord& j : *s.jobs.mutable_jobs()) {
    for (const auto& [d, fed, ballistic] : {std::tuple{2.5, 10.0, 100}, std::tuple{15.0, 1.0, 10}}) {
      v1::GroupTally* g = j.mutable_result()->add_groups();
      g->set_diameter_mm(d);
      const int kept = d > 10 && j.level() == "15" ? 5 : ballistic;
      g->set_sample_count(kept);
      g->mutable_delimitation()->set_fed_mass_kg(fed);
      g->mutable_delimitation()->set_ballistic_count(ballistic);
      g->mutable_delimitation()->set_delimited_count(ballistic);
      g->mutable_delimitation()->set_ideal_mass_kg(fed / 10.0);
    }
  }
  const std::string html = CutterSweepHtml(s);
  EXPECT_NE(html.find("<figure id=\"fig-fse-free-aperture_mm\">"), std::string::npos);
  EXPECT_EQ(Count(html, "data-points=\"2\""), 7u);  // and its two groups' lines
  EXPECT_NE(html.find("15 mm at 15: 52.4 %"), std::string::npos);
  EXPECT_NE(html.find("2.5 mm at 15: 104.8 %"), std::string::npos);
}

}  // namespace
}  // namespace crosscut::report

namespace crosscut::report {
namespace {

v1::Comparison ThreeRows() {
  v1::Comparison c;
  c.set_id(3);
  c.set_model("bare");
  c.set_measurement_set("drops");
  c.set_scale("smoke");
  c.set_chi2(30.0);
  c.set_dof(3);
  const double z[] = {0.5, 5.0, -1.0};
  for (int i = 0; i < 3; ++i) {
    v1::ComparisonRow* r = c.add_rows();
    r->set_scenario("sphere_drop");
    r->set_condition("drop_height_m=" + std::to_string(i + 1));
    r->set_observable(i < 2 ? "rebound_ratio" : "impact_speed_m_s");
    r->set_measured(1.0);
    r->set_u(0.1);
    r->set_predicted(1.0 + 0.1 * z[i]);
    r->set_se(0.0);
    r->set_z(z[i]);
  }
  return c;
}

TEST(LoopReport, AComparisonDrawsEveryZAndEachObservablesMeasuredAgainstPredicted) {
  const std::string html = ComparisonHtml(ThreeRows(), "now");
  EXPECT_NE(html.find(R"(<figure id="fig-z">)"), std::string::npos);
  EXPECT_NE(html.find(R"(data-series="sphere_drop.rebound_ratio" data-points="2")"), std::string::npos);
  EXPECT_NE(html.find(R"(data-series="sphere_drop.impact_speed_m_s" data-points="1")"), std::string::npos);
  EXPECT_NE(html.find(R"(<figure id="fig-measured-sphere_drop.rebound_ratio">)"), std::string::npos);
  // Only the row at z = 5 lies beyond 2 sigma: ringed in the z plot and in its observable's.
  EXPECT_EQ(Count(html, "class=\"flagged\""), 2u);
  EXPECT_NE(html.find("chi^2/dof = 10"), std::string::npos);
}

TEST(LoopReport, TheHistoryDrawsOneLinePerMeasurementSetOnALogAxis) {
  v1::ComparisonList list;
  for (const auto& [model, set, chi2] : {std::tuple{"bare", "a", 870.0}, std::tuple{"bare", "b", 50.0},
                                         std::tuple{"wet", "a", 11.0}}) {
    v1::Comparison* c = list.add_comparisons();
    c->set_model(model);
    c->set_measurement_set(set);
    c->set_chi2(chi2);
    c->set_dof(10);
  }
  const std::string html = HistoryHtml(list, "", "now");
  EXPECT_NE(html.find(R"(<figure id="fig-history">)"), std::string::npos);
  EXPECT_NE(html.find(R"(data-series="a" data-points="2")"), std::string::npos);
  EXPECT_NE(html.find(R"(data-series="b" data-points="1")"), std::string::npos);
  // Decades on the log axis: 1, 10 and 100 (the values run from 1.1 to 87).
  for (const char* tick : {">1</text>", ">10</text>", ">100</text>"})
    EXPECT_NE(html.find(tick), std::string::npos) << tick;
}

TEST(LoopReport, ADiagnosisDrawsOneBarPerCandidateAndSaysItsVerdict) {
  DiagnosisSummary d{.model = "bare", .measurements = "drops", .scale = "smoke", .replicates = 1,
                     .rows = 10, .chi2_per_dof_before = 961.0,
                     .verdict = "effect: air_drag (air_density = 4.3 +/- 0.05 kg/m^3)"};
  d.candidates = {{.name = "air_drag", .strength = "air_density = 4.3", .chi2_per_dof_after = 0.8, .significant = true},
                  {.name = "adhesion_wall", .strength = "f = 0", .chi2_per_dof_after = 961.0}};
  const std::string html = DiagnosisHtml(d, "now");
  EXPECT_NE(html.find(R"(<figure id="fig-candidates">)"), std::string::npos);
  EXPECT_EQ(Count(html, "class=\"bar\""), 2u);
  EXPECT_NE(html.find("effect: air_drag (air_density = 4.3 +/- 0.05 kg/m^3)"), std::string::npos);
}

}  // namespace
}  // namespace crosscut::report

namespace crosscut::report {
namespace {

// y = 10 + 5 A - 2 B over A, B in [0, 1], the goal 12 +/- 2: the best solution A = 0.4,
// B = 0; each factor's section has 21 points and the best one.
TEST(CalibrationReport, DrawsEachResponseAndTheDesirabilityAlongEachFactorThroughTheBest) {
  analysis::CalibrationProblem p;
  p.factors = {{"rolling_friction", "A", 0.0, 1.0}, {"sliding_friction", "B", 0.0, 1.0}};
  absl::StatusOr<analysis::Polynomial> y = analysis::ParsePolynomial("10 + 5*A - 2*B", {"A", "B"}, "test");
  ASSERT_TRUE(y.ok()) << y.status();
  p.responses = {{"lifting_cylinder.repose_angle_deg", *y, {"lifting_cylinder.repose_angle_deg", 10, 12, 14}}};
  analysis::Solution best{{0.4, 0.0}, 1.0, {12.0}, {1.0}};
  const std::string html = CalibrationHtml(p, {best}, "test.yaml", "now");
  EXPECT_NE(html.find(R"(<figure id="fig-response-lifting_cylinder.repose_angle_deg">)"), std::string::npos);
  EXPECT_NE(html.find(R"(<figure id="fig-desirability">)"), std::string::npos);
  EXPECT_EQ(Count(html, "data-points=\"22\""), 4u);  // 2 factors x 2 figures
  EXPECT_EQ(Count(html, "class=\"flagged\""), 4u);   // the best solution on each section
  EXPECT_NE(html.find("best: rolling_friction = 0.4"), std::string::npos);
}

}  // namespace
}  // namespace crosscut::report
