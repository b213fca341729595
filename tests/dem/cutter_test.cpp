#include "dem/scenarios/cutter.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <set>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"

namespace dem::scenario {
namespace {

// A cutter run cheap enough for a unit test: only the two coarsest kinds of particle,
// a stream two largest diameters wide.
CutterParams CoarseRun() {
  CutterParams p;
  p.scale = Scale::kSmoke;
  p.ore.groups = {{15.0, 0.40, 1.98}, {10.0, 0.60, 2.77}};
  p.simulated_width_m = 0.03;
  p.particle_scale = 1.0;
  p.drain_time_s = 0.3;
  p.threads = 1;
  return p;
}

TEST(CutterParams, OutOfRangeValuesAreRefusedWithNameValueAndRange) {
  CutterParams p;
  p.aperture_mm = 0.0;
  absl::Status s = ValidateCutter(p);
  EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(s.message().find("aperture_mm=0 must be in [1, 1000] mm"), std::string::npos)
      << s.message();

  p = CutterParams();
  p.cutter_angle_deg = 5.0;
  s = ValidateCutter(p);
  EXPECT_NE(s.message().find("cutter_angle_deg=5 must be in [10, 80] deg"), std::string::npos)
      << s.message();

  p = CutterParams();
  p.velocity_cm_s = std::nan("");
  EXPECT_NE(ValidateCutter(p).message().find("velocity_cm_s=nan"), std::string::npos);

  p = CutterParams();
  p.ore.groups[0].mass_fraction = 0.10;  // sums to 1.05
  s = ValidateCutter(p);
  EXPECT_NE(s.message().find("mass_fraction sums to 1.05"), std::string::npos) << s.message();

  p = CutterParams();
  p.ore.model_spec = "normal=hysteretic_linear(restitution=0.3) tangential=coulomb_sprig";
  s = ValidateCutter(p);
  EXPECT_NE(s.message().find("coulomb_spring"), std::string::npos) << s.message();  // did you mean

  p = CutterParams();
  p.ore.rolling_friction = 20.0;
  s = ValidateCutter(p);
  EXPECT_NE(s.message().find("rolling_friction"), std::string::npos) << s.message();

  p = CutterParams();
  p.simulated_width_m = 0.8;
  EXPECT_NE(ValidateCutter(p).message().find("simulated_width_m=0.8 must not exceed"),
            std::string::npos);
  EXPECT_TRUE(ValidateCutter(CutterParams()).ok());
}

// Every preset must keep what decides extraction (the list): aperture / d_max,
// the mass flux per unit stream width and the size ratios; it may coarsen and narrow.
TEST(CutterPreset, EachPresetKeepsApertureToLargestDiameterAndTheMassFluxPerWidth) {
  CutterParams plant;  // the paper's baseline: A 60 mm, 73 t/h on a 0.5 m load
  const double flux = plant.feed_t_h / 3.6 / plant.stream_width_m;
  struct Expected {
    Scale scale;
    double particle_scale, width_m;
  };
  for (const Expected& e : {Expected{Scale::kSmoke, 4.0, 0.12}, Expected{Scale::kStandard, 2.0, 0.12},
                            Expected{Scale::kPaper, 1.0, 0.5}}) {
    CutterParams p = plant;
    p.scale = e.scale;
    const CutterPreset preset = ResolveCutterPreset(p);
    SCOPED_TRACE(ScaleName(e.scale));
    EXPECT_DOUBLE_EQ(preset.particle_scale, e.particle_scale);
    EXPECT_DOUBLE_EQ(preset.largest_diameter_mm, 15.0 * e.particle_scale);
    EXPECT_DOUBLE_EQ(preset.aperture_mm / preset.largest_diameter_mm, 4.0);
    EXPECT_NEAR(preset.simulated_width_m, e.width_m, 1e-12);
    EXPECT_NEAR(preset.simulated_feed_kg_s / preset.simulated_width_m, flux, 1e-9);
  }
  // The overrides win: the paper's sizes in a standard run narrow the stream to 4 x 15 mm.
  CutterParams real = plant;
  real.particle_scale = 1.0;
  EXPECT_NEAR(ResolveCutterPreset(real).simulated_width_m, 0.06, 1e-12);
  real.simulated_width_m = 0.2;
  EXPECT_NEAR(ResolveCutterPreset(real).simulated_feed_kg_s, flux * 0.2, 1e-9);
}

TEST(StratifiedFeed, FedMassFollowsTheDistributionToOneParticlePerGroup) {
  const std::vector<SizeGroup> groups = PaperSizeGroups();
  StratifiedFeed feed(groups, 2830.0);
  std::vector<double> mass(groups.size(), 0.0);
  double total = 0.0;
  for (int batch = 0; batch < 500; ++batch) {
    for (uint8_t g : feed.Next(0.037)) mass[g] += feed.ParticleMass(g);
    total += 0.037;
    for (size_t g = 0; g < groups.size(); ++g) {
      EXPECT_LE(std::abs(mass[g] - total * groups[g].mass_fraction),
                0.5 * feed.ParticleMass(g) + 1e-12)
          << "group " << g << " after batch " << batch;
    }
  }
}

// With a random phase each group starts owing up to half a particle either way: the fed
// mass keeps within one particle of the target, and seeds release the coarsest group's
// particles at different batches (without the phase, at the same batch in every seed).
TEST(StratifiedFeed, ARandomPhaseKeepsToOneParticleAndMovesWhenTheCoarsestGroupIsReleased) {
  const std::vector<SizeGroup> groups = PaperSizeGroups();
  std::set<int> first_coarse_batch;
  for (uint64_t seed = 1; seed <= 8; ++seed) {
    StratifiedFeed feed(groups, 2830.0);
    std::mt19937_64 rng(seed);
    feed.RandomisePhase(rng);
    std::vector<double> mass(groups.size(), 0.0);
    double total = 0.0;
    int first = -1;
    for (int batch = 0; batch < 500; ++batch) {
      for (uint8_t g : feed.Next(0.037)) {
        mass[g] += feed.ParticleMass(g);
        if (g == 0 && first < 0) first = batch;
      }
      total += 0.037;
      for (size_t g = 0; g < groups.size(); ++g)
        ASSERT_LE(std::abs(mass[g] - total * groups[g].mass_fraction), feed.ParticleMass(g) + 1e-12)
            << "seed " << seed << ", group " << g << " after batch " << batch;
    }
    first_coarse_batch.insert(first);
  }
  // A 15 mm particle (5.0 g) is owed every 2.7 batches of 37 g: the first release falls in
  // batch 0, 1 or 2, and the eight seeds meet all three.
  EXPECT_EQ(first_coarse_batch, (std::set<int>{0, 1, 2}));
}

// Two runs of a coarse group of 1 g particles and a fine one of 0.1 g. Run 1 delimited
// none of the coarse group; run 2 delimited 2 and kept 1.
CutterResult TwoGroupRun(int64_t coarse_lot, int64_t coarse_delimited, int64_t coarse_sample,
                         int64_t fine_lot, int64_t fine_delimited, int64_t fine_sample) {
  CutterResult r;
  r.groups.resize(2);
  const int64_t lot[2] = {coarse_lot, fine_lot}, delimited[2] = {coarse_delimited, fine_delimited},
                sample[2] = {coarse_sample, fine_sample};
  const double mass_kg[2] = {1e-3, 1e-4}, diameter_mm[2] = {10.0, 5.0};
  for (int g = 0; g < 2; ++g) {
    GroupTally& t = r.groups[g];
    t.ore_diameter_mm = diameter_mm[g];
    t.particle_mass_kg = mass_kg[g];
    t.lot_count = lot[g];
    t.delimited_count = delimited[g];
    t.sample_count = sample[g];
    t.ballistic_count = 7 - g;
    t.gained_count = 3 * g;
    t.lot_mass_kg = lot[g] * mass_kg[g];
    t.sample_mass_kg = sample[g] * mass_kg[g];
    r.lot_mass_kg += t.lot_mass_kg;
    r.sample_mass_kg += t.sample_mass_kg;
  }
  return r;
}

// The pooled Eq. 1's jackknife leaves out one run at a time: undefined for two runs; for
// three it is sqrt(2/3 sum (E_-r - mean)^2) over the three leave-one-out pools.
TEST(PoolCutterRuns, ThePooledEquationOnesJackknifeLeavesOutOneRunAtATime) {
  const std::vector<CutterResult> two = {TwoGroupRun(3, 0, 0, 100, 40, 40),
                                         TwoGroupRun(5, 2, 1, 100, 50, 45)};
  EXPECT_TRUE(std::isnan((*PoolCutterRuns(two))[0].extraction_jackknife_se_pct));
  const std::vector<CutterResult> runs = {TwoGroupRun(3, 0, 0, 100, 40, 40),
                                          TwoGroupRun(5, 2, 1, 100, 50, 45),
                                          TwoGroupRun(4, 3, 3, 100, 50, 50)};
  // Coarse lot/sample g and fine lot/sample g of each run: (3, 0 | 10, 4), (5, 1 | 10, 4.5),
  // (4, 3 | 10, 5). Leaving out run r, E = 100 (s_c / (s_c + s_f)) / (l_c / (l_c + l_f)).
  const auto eq1 = [](double lc, double sc, double lf, double sf) {
    return 100.0 * (sc / (sc + sf)) / (lc / (lc + lf));
  };
  const double e[3] = {eq1(9, 4, 20, 9.5), eq1(7, 3, 20, 9.0), eq1(8, 1, 20, 8.5)};
  const double mean = (e[0] + e[1] + e[2]) / 3;
  double ss = 0;
  for (double x : e) ss += (x - mean) * (x - mean);
  EXPECT_NEAR((*PoolCutterRuns(runs))[0].extraction_jackknife_se_pct, std::sqrt(2.0 / 3.0 * ss),
              1e-9);
}

TEST(PoolCutterRuns, PoolsTheSummedTalliesAndLeavesAnUndelimitedGroupsRetentionUndefined) {
  const std::vector<CutterResult> runs = {TwoGroupRun(3, 0, 0, 100, 40, 40),
                                          TwoGroupRun(5, 2, 1, 100, 50, 45)};
  absl::StatusOr<std::vector<PooledGroupTally>> pooled = PoolCutterRuns(runs);
  ASSERT_TRUE(pooled.ok()) << pooled.status();
  ASSERT_EQ(pooled->size(), 2u);
  const PooledGroupTally& coarse = (*pooled)[0];
  const PooledGroupTally& fine = (*pooled)[1];
  EXPECT_EQ(coarse.lot_count, 8);
  EXPECT_EQ(coarse.delimited_count, 2);
  EXPECT_EQ(coarse.sample_count, 1);
  // Summed lot 8 g + 20 g, sample 1 g + 8.5 g: Eq. 1 = (1 / 9.5) / (8 / 28).
  EXPECT_NEAR(coarse.extraction_pct, 100.0 * (1.0 / 9.5) / (8.0 / 28.0), 1e-9);
  EXPECT_NEAR(fine.extraction_pct, 100.0 * (8.5 / 9.5) / (20.0 / 28.0), 1e-9);
  // Retention over both runs is 1 of 2, not the mean of run 1's "nothing" and run 2's 50 %.
  EXPECT_EQ(coarse.ballistic_count, 2 * 7);
  EXPECT_EQ(fine.gained_count, 2 * 3);
  EXPECT_NEAR(coarse.retention_pct, 50.0, 1e-12);
  EXPECT_NEAR(fine.retention_pct, 100.0 * 85.0 / 90.0, 1e-12);

  const std::vector<CutterResult> none = {TwoGroupRun(3, 0, 0, 100, 40, 40)};
  EXPECT_TRUE(std::isnan(PoolCutterRuns(none)->front().retention_pct));
  EXPECT_TRUE(PoolCutterRuns({})->empty());

  std::vector<CutterResult> mismatched = runs;
  mismatched[1].groups[1].ore_diameter_mm = 6.3;
  absl::StatusOr<std::vector<PooledGroupTally>> refused = PoolCutterRuns(mismatched);
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.status().message().find("group 1 of run 1 is 6.3 mm, of run 0 5 mm"),
            std::string::npos)
      << refused.status();
}

TEST(PlaceSpheres, PlacesWithoutOverlapInsideTheBox) {
  std::mt19937_64 rng(7);
  std::vector<double> radii(300, 0.002);
  for (int k = 0; k < 20; ++k) radii[k] = 0.006;
  const Vec3 lo(0, 0, 0), hi(0.05, 0.05, 0.05);
  const std::vector<std::pair<Vec3, double>> obstacles = {{Vec3(0.025, 0.025, 0.025), 0.01}};
  Placement placed = PlaceSpheres(radii, lo, hi, obstacles, rng);
  ASSERT_EQ(placed.placed.size(), radii.size());
  for (size_t a = 0; a < placed.placed.size(); ++a) {
    const double ra = radii[placed.placed[a]];
    const Vec3& pa = placed.positions[a];
    EXPECT_TRUE(((pa.array() - ra) >= lo.array()).all() && ((pa.array() + ra) <= hi.array()).all());
    EXPECT_GE((pa - obstacles[0].first).norm(), ra + obstacles[0].second);
    for (size_t b = a + 1; b < placed.placed.size(); ++b) {
      EXPECT_GE((pa - placed.positions[b]).norm(), ra + radii[placed.placed[b]]);
    }
  }
}

TEST(Cutter, MassBalanceClosesToTheLastParticleInEveryGroup) {
  absl::StatusOr<CutterResult> r = RunCutter(CoarseRun(), {});
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_TRUE(r->mass_balance_ok) << r->mass_balance_note;
  int64_t inserted = 0;
  for (const GroupTally& g : r->groups) {
    EXPECT_EQ(g.inserted_count, g.sample_count + g.reject_count + g.left_count + g.in_flight_count);
    EXPECT_GT(g.lot_count, 0);
    EXPECT_GT(g.sample_count, 0) << g.ore_diameter_mm << " mm";
    EXPECT_DOUBLE_EQ(g.sample_mass_kg, g.sample_count * g.particle_mass_kg);
    inserted += g.inserted_count;
  }
  EXPECT_EQ(inserted, r->particles_inserted);
  EXPECT_GT(r->ideal_increment_kg, 0.0);
}

TEST(Cutter, ACompositeOfThreeStrokesCollectsThreeIncrementsAndClosesItsBalance) {
  CutterParams one = CoarseRun(), three = CoarseRun();
  three.cuts = 3;
  absl::StatusOr<CutterResult> a = RunCutter(one, {}), b = RunCutter(three, {});
  ASSERT_TRUE(a.ok() && b.ok()) << a.status() << b.status();
  EXPECT_TRUE(b->mass_balance_ok) << b->mass_balance_note;
  EXPECT_EQ(b->cuts, 3);
  // Three windows of the aperture over the same stream, forth, back and forth again.
  EXPECT_NEAR(b->lot_window_s, 3.0 * a->lot_window_s, 1e-9);
  // The stream is steady, so the lot and the sample each hold about three increments'
  // mass, and the composite's ideal increment is three times one stroke's.
  EXPECT_NEAR(b->lot_mass_kg / a->lot_mass_kg, 3.0, 0.6);
  EXPECT_NEAR(b->sample_mass_kg / a->sample_mass_kg, 3.0, 0.6);
  EXPECT_NEAR(b->ideal_increment_kg / a->ideal_increment_kg, 3.0, 0.6);
  // A correct cutter at constant speed takes Q W / V each stroke, either way. Gy's terms:
  // it delimits Q W / V (the particles whose centres cross the lip plane between the lips)
  // and, as nothing bounces or spills out of it, keeps all it delimits. Absolute
  // extraction = delimitation x retention tells a user which of the two a design breaks.
  EXPECT_NEAR(b->sample_mass_kg / b->ideal_increment_kg, 1.0, 0.15);
  double delimited_kg = 0.0, ballistic_kg = 0.0;
  for (const GroupTally& g : b->groups) {
    EXPECT_EQ(g.inserted_count, g.sample_count + g.reject_count + g.left_count + g.in_flight_count);
    // Every particle is judged once at the mouth plane, so the mouth's account closes.
    EXPECT_EQ(g.delimited_count, g.ballistic_count - g.turned_away_at_edges_count -
                                     g.turned_away_in_clear_count + g.gained_count)
        << g.ore_diameter_mm << " mm";
    EXPECT_GE(g.turned_away_at_edges_count, 0);
    EXPECT_GE(g.turned_away_in_clear_count, 0);
    ballistic_kg += g.ballistic_count * g.particle_mass_kg;
    EXPECT_LE(g.sample_count, g.delimited_count) << g.ore_diameter_mm << " mm";
    if (g.delimited_count > 0) {
      EXPECT_NEAR(g.absolute_extraction_pct, g.delimitation_pct * g.retention_pct / 100.0, 1e-9);
    } else {
      EXPECT_TRUE(std::isnan(g.retention_pct)) << g.ore_diameter_mm << " mm";
      EXPECT_EQ(g.absolute_extraction_pct, 0.0) << g.ore_diameter_mm << " mm";
    }
    delimited_kg += g.delimited_count * g.particle_mass_kg;
  }
  EXPECT_NEAR(delimited_kg / b->ideal_increment_kg, 1.0, 0.15);
  // Free fall from 2 d_max carries the stream's particles to the lip plane, where a cutter
  // at constant speed has Q W / V of them between its lips: the ballistic count is the
  // ideal increment, predicted particle by particle instead of from the lot's flow rate.
  EXPECT_NEAR(ballistic_kg / b->ideal_increment_kg, 1.0, 0.15);
  EXPECT_GT(b->sample_mass_kg / delimited_kg, 0.95);
  CutterParams bad = CoarseRun();
  bad.cuts = 0;
  EXPECT_NE(ValidateCutter(bad).message().find("cuts=0 must be in [1, 50]"), std::string::npos);
}

TEST(Cutter, AStreamUpstreamOfTheFlapsEdgeIsMetByParkingTheCutterFurtherUpstream) {
  // A slow belt drops the ore short of the flap: the stream falls upstream of the flap's
  // lower edge, where the cutter was parked to reach full speed.
  CutterParams slow = CoarseRun();
  slow.belt_speed_m_s = 0.3;
  absl::StatusOr<CutterResult> r = RunCutter(slow, {});
  ASSERT_TRUE(r.ok()) << r.status();
  // The parking is noted (a thin stream may also widen the pilot window, a note of its own).
  EXPECT_TRUE(std::any_of(r->run_notes.begin(), r->run_notes.end(), [](const std::string& n) {
    return n.find("parked") != std::string::npos;
  })) << absl::StrJoin(r->run_notes, "; ");
  EXPECT_TRUE(r->mass_balance_ok) << r->mass_balance_note;
  // Still one full-speed pass over the whole stream: what headed between the lips is taken.
  // Not held to the ideal increment Q W / V: this thin, slow stream arrives in pulses, and
  // one stroke's increment held 0.81 of it at 10 steps per stage and 1.22 at 5 (72 and 100
  // ballistic particles), the same lot flow both times.
  int64_t ballistic = 0, sample = 0;
  for (const GroupTally& g : r->groups) {
    ballistic += g.ballistic_count;
    sample += g.sample_count;
  }
  ASSERT_GT(ballistic, 50);
  EXPECT_NEAR(static_cast<double>(sample) / ballistic, 1.0, 0.1);
  // At the default belt speed nothing is adapted.
  absl::StatusOr<CutterResult> normal = RunCutter(CoarseRun(), {});
  ASSERT_TRUE(normal.ok()) << normal.status();
  EXPECT_TRUE(normal->run_notes.empty());
}

TEST(Cutter, TheStoppingRuleEndsTheStrokesAtTheFirstCheckWithinItsLimitWhateverTheThreads) {
  // A limit no run meets strikes every stroke allowed and checks after strokes 3 and 4.
  CutterParams never = CoarseRun();
  never.until_fse_free_se_pct = 1e-6;
  never.max_cuts = 5;
  never.threads = 2;
  absl::StatusOr<CutterResult> a = RunCutter(never, {});
  ASSERT_TRUE(a.ok()) << a.status();
  EXPECT_EQ(a->cuts, 5);
  ASSERT_EQ(a->stopping_checks.size(), 2u);
  EXPECT_NE(a->stop_reason.find("max_cuts=5 strokes struck without meeting the stopping rule"),
            std::string::npos)
      << a->stop_reason;
  // The same run with the limit at a check's largest SE stops there: the run is the same up to
  // that check, on one thread or two.
  const auto& checks = a->stopping_checks;
  const size_t stop_at = checks[1].largest_se_pct < checks[0].largest_se_pct ? 1 : 0;
  CutterParams within = CoarseRun();
  within.until_fse_free_se_pct = checks[stop_at].largest_se_pct;
  within.max_cuts = 5;
  absl::StatusOr<CutterResult> b = RunCutter(within, {});
  ASSERT_TRUE(b.ok()) << b.status();
  const int strokes = checks[stop_at].strokes;
  EXPECT_EQ(b->cuts, strokes);
  ASSERT_EQ(b->stopping_checks.size(), stop_at + 1);
  for (size_t k = 0; k <= stop_at; ++k)
    EXPECT_EQ(b->stopping_checks[k].largest_se_pct, checks[k].largest_se_pct) << k;
  EXPECT_NE(b->stop_reason.find(absl::StrCat("stopping rule met after ", strokes, " strokes")),
            std::string::npos)
      << b->stop_reason;
  EXPECT_TRUE(b->mass_balance_ok) << b->mass_balance_note;
  EXPECT_NEAR(b->lot_window_s, a->lot_window_s * strokes / 5.0, 1e-9);
  EXPECT_LT(b->simulated_time_s, a->simulated_time_s);
  for (const GroupTally& g : b->groups) {
    EXPECT_TRUE(std::isfinite(g.fse_free_stroke_se_pct)) << g.ore_diameter_mm << " mm";
    EXPECT_GE(g.fse_free_extraction_se_pct, g.fse_free_counting_se_pct);
    EXPECT_GE(g.fse_free_extraction_se_pct, g.fse_free_stroke_se_pct);
  }
  // The rule needs three strokes for its jackknife, and a limit in [0, 100] %.
  within.max_cuts = 2;
  EXPECT_NE(ValidateCutter(within).message().find("max_cuts=2 must be in [3, 50]"),
            std::string::npos)
      << ValidateCutter(within);
  within.max_cuts = 5;
  within.until_eq1_se_pct = -1.0;
  EXPECT_NE(ValidateCutter(within).message().find("until_eq1_se_pct=-1 % must be in [0, 100]"),
            std::string::npos)
      << ValidateCutter(within);
}

TEST(Cutter, TalliesDoNotDependOnTheThreadCount) {
  CutterParams one = CoarseRun(), two = CoarseRun();
  two.threads = 2;
  absl::StatusOr<CutterResult> a = RunCutter(one, {}), b = RunCutter(two, {});
  ASSERT_TRUE(a.ok() && b.ok());
  ASSERT_EQ(a->groups.size(), b->groups.size());
  for (size_t g = 0; g < a->groups.size(); ++g) {
    EXPECT_EQ(a->groups[g].lot_count, b->groups[g].lot_count);
    EXPECT_EQ(a->groups[g].sample_count, b->groups[g].sample_count);
    EXPECT_EQ(a->groups[g].reject_count, b->groups[g].reject_count);
  }
  EXPECT_EQ(a->steps, b->steps);
}

}  // namespace
}  // namespace dem::scenario

namespace dem::scenario {
namespace {

// Paper Table 2 extremes at the smoke preset (paper size distribution, coarsened x4 with
// the aperture), two seeds each: these are the cases the paper calls failures.
CutterParams SmokeRun(uint64_t seed) {
  CutterParams p;
  p.scale = Scale::kSmoke;
  p.seed = seed;
  p.threads = 1;
  return p;
}

// A thin stream reaches the lip plane in pulses. Seed 3 of the smoke preset at 20 steps per
// stage (the time-step study, docs/physics.md) once put the 50 ms pilot window between two:
// 8 particles crossed in it and the run failed. The window now widens a pulse at a time;
// the slow belt's thin stream of two coarse groups needs it.
TEST(CutterSmoke, AStreamArrivingInPulsesWidensThePilotWindowRatherThanFailing) {
  CutterParams p = CoarseRun();
  p.belt_speed_m_s = 0.3;
  absl::StatusOr<CutterResult> r = RunCutter(p, {});
  ASSERT_TRUE(r.ok()) << r.status();
  const auto widened = std::find_if(r->run_notes.begin(), r->run_notes.end(), [](const auto& n) {
    return n.find("pilot window widened") != std::string::npos;
  });
  EXPECT_NE(widened, r->run_notes.end()) << absl::StrJoin(r->run_notes, "; ");
  EXPECT_TRUE(r->mass_balance_ok) << r->mass_balance_note;
  EXPECT_GT(r->sample_mass_kg, 0.0);
}

TEST(CutterSmoke, ShallowCutterAngleHoldsTheSampleInTheCutter) {
  for (uint64_t seed : {1, 2}) {
    CutterParams p = SmokeRun(seed);
    p.cutter_angle_deg = 20.0;  // paper: blockage below 50 deg
    absl::StatusOr<CutterResult> r = RunCutter(p, {});
    ASSERT_TRUE(r.ok()) << r.status();
    EXPECT_TRUE(r->mass_balance_ok) << r->mass_balance_note;
    EXPECT_TRUE(r->obstructed) << "seed " << seed;
    EXPECT_GT(r->held_in_cutter_kg, 0.05 * r->ideal_increment_kg) << "seed " << seed;
  }
}

TEST(Cutter, KnifeEdgedSlotOfOneLargestDiameterStillTakesTheCoarsestGroup) {
  // Gy's rule of the centre of gravity: at sharp lips a particle is taken when its centre
  // falls between them, whatever its size, because a lip edge it strikes with its centre
  // inside the slot pushes it towards the middle. So even a slot exactly one largest
  // diameter wide takes the coarsest group at about 100 % (Eq. 1), where the paper (whose
  // cutter obstructed at 1 D, its Figure 7) reports 42.9 %. The paper's ore puts 0.4 to 3 coarse
  // particles in an affordable increment; a coarse-rich ore (60 % at 15 mm, 40 % at 10 mm)
  // in a 60 mm slice of the stream gives the claim enough of them.
  for (uint64_t seed : {1, 2}) {
    CutterParams p = CoarseRun();
    p.ore.groups = {{15.0, 0.60, 1.98}, {10.0, 0.40, 2.77}};
    p.simulated_width_m = 0.06;
    p.seed = seed;
    p.aperture_mm = 15.0;
    absl::StatusOr<CutterResult> r = RunCutter(p, {});
    ASSERT_TRUE(r.ok()) << r.status();
    EXPECT_TRUE(r->mass_balance_ok) << r->mass_balance_note;
    ASSERT_GE(r->groups[0].lot_count, 10) << "seed " << seed;
    EXPECT_GT(r->groups[0].sample_count, 0) << "seed " << seed;
    EXPECT_GT(r->groups[0].extraction_pct, 50.0) << "seed " << seed;
  }
}

}  // namespace
}  // namespace dem::scenario
