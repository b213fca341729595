// Eq. 1 without the fundamental sampling error per level of a sweep, from its jobs' counts.
#include "client/fse_free_cells.h"

#include <gtest/gtest.h>

#include <cmath>

#include "dem/scenarios/fse_free.h"

namespace crosscut {
namespace {

// A done cutter job of two groups (15 and 10 mm, 1 kg fed each): `kept` of 10 coarse
// particles heading between the lips kept, all 50 of the fine ones.
v1::JobRecord CutterJob(const std::string& level, int64_t kept, double fed_kg = 1.0) {
  v1::JobRecord j;
  j.set_parameter("aperture_mm");
  j.set_level(level);
  j.set_state(v1::DONE);
  for (auto [diameter, ballistic, sample] :
       {std::tuple{15.0, int64_t{10}, kept}, std::tuple{10.0, int64_t{50}, int64_t{50}}}) {
    v1::GroupTally* g = j.mutable_result()->add_groups();
    g->set_diameter_mm(diameter);
    g->set_sample_count(sample);
    v1::Delimitation* d = g->mutable_delimitation();
    d->set_ideal_mass_kg(1.0);
    d->set_ballistic_count(ballistic);
    d->set_turned_away_at_edges_count(ballistic - sample);
    d->set_delimited_count(sample);
    d->set_fed_mass_kg(fed_kg);
  }
  return j;
}

// Three runs at 60 mm pool their counts (24 of 30 coarse kept: capture 0.8, E = 80 / 0.9)
// and take the jackknife SE; one run at 15 mm takes the counting SE; a job reported
// before the fed mass was kept, and a failed one, add nothing.
TEST(FseFreeByLevel, PoolsALevelsRunsAndTakesTheJackknifeFromThreeRunsAndTheCountingSEBelow) {
  v1::JobList jobs;
  *jobs.add_jobs() = CutterJob("60", 10);
  *jobs.add_jobs() = CutterJob("60", 8);
  *jobs.add_jobs() = CutterJob("60", 6);
  *jobs.add_jobs() = CutterJob("60", 0, 0.0);  // before schema 5: no fed mass
  v1::JobRecord failed = CutterJob("60", 0);
  failed.set_state(v1::FAILED);
  *jobs.add_jobs() = failed;
  *jobs.add_jobs() = CutterJob("15", 5);
  const std::map<FseFreeKey, FseFreeCell> cells = FseFreeByLevel(jobs);
  ASSERT_EQ(cells.size(), 4u);
  const FseFreeCell& coarse = cells.at({"aperture_mm", "60", 15.0});
  EXPECT_EQ(coarse.n, 3);
  EXPECT_EQ(coarse.ballistic_count, 30);
  EXPECT_NEAR(coarse.pct, 80.0 / 0.9, 1e-12);
  EXPECT_EQ(coarse.se_basis, "jackknife");
  // The same runs through the estimator's own jackknife.
  std::vector<std::vector<dem::scenario::CaptureCounts>> runs;
  for (int64_t kept : {10, 8, 6})
    runs.push_back({{1.0, 10, 10 - kept, 0, kept, kept}, {1.0, 50, 0, 0, 50, 50}});
  EXPECT_DOUBLE_EQ(coarse.se_pct, *dem::scenario::FseFreeJackknifeSe(runs)[0]);
  const FseFreeCell& single = cells.at({"aperture_mm", "15", 15.0});
  EXPECT_EQ(single.n, 1);
  EXPECT_EQ(single.se_basis, "counting");
  EXPECT_NEAR(single.pct, 50.0 / 0.75, 1e-12);
  EXPECT_TRUE(std::isfinite(single.se_pct));
}

}  // namespace
}  // namespace crosscut
