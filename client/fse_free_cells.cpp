#include "client/fse_free_cells.h"

#include <cmath>
#include <utility>
#include <vector>

#include "dem/scenarios/fse_free.h"
#include "server/convert.h"

namespace crosscut {
namespace {

struct LevelRuns {
  std::vector<double> diameters;  // the first run's groups, in order
  std::vector<std::vector<dem::scenario::CaptureCounts>> runs;
};

// A done cutter job's counts, or nothing when a group lacks its delimitation or fed mass
// (lab tests; results reported before schema 5) or its groups differ from the level's.
void AddRun(const v1::JobRecord& job, LevelRuns& level) {
  std::vector<double> diameters;
  std::vector<dem::scenario::CaptureCounts> run;
  for (const dem::scenario::GroupOutcome& g : ToScenarioOutcome(job.result()).groups) {
    diameters.push_back(g.diameter_mm);
    run.push_back(g.delimitation ? dem::scenario::CaptureOf(*g.delimitation, g.sample_count)
                                 : dem::scenario::CaptureCounts{.sample = g.sample_count});
  }
  double fed = 0.0;
  for (const auto& c : run) fed += c.fed_mass_kg;
  if (run.empty() || !(fed > 0.0)) return;
  if (level.runs.empty()) level.diameters = diameters;
  if (diameters != level.diameters) return;
  level.runs.push_back(std::move(run));
}

}  // namespace

std::map<FseFreeKey, FseFreeCell> FseFreeByLevel(const v1::JobList& jobs) {
  std::map<std::pair<std::string, std::string>, LevelRuns> levels;
  for (const v1::JobRecord& job : jobs.jobs()) {
    if (job.state() != v1::DONE || job.result().groups_size() == 0) continue;
    AddRun(job, levels[{job.parameter(), job.level()}]);
  }
  std::map<FseFreeKey, FseFreeCell> out;
  for (const auto& [key, level] : levels) {
    if (level.runs.empty()) continue;
    const std::vector<dem::scenario::CaptureCounts> sum =
        dem::scenario::SumCaptureCounts(level.runs);
    const std::vector<dem::scenario::FseFreeGroup> pooled = dem::scenario::FseFreeExtraction(sum);
    const std::vector<std::optional<double>> jackknife =
        dem::scenario::FseFreeJackknifeSe(level.runs);
    for (size_t g = 0; g < level.diameters.size(); ++g) {
      FseFreeCell cell;
      cell.pct = pooled[g].extraction_pct.value_or(std::nan(""));
      // The larger of the two: the jackknife cannot see what no run happened to show (a
      // group that never lost one of its few particles), the counting SE what moves the
      // runs' fates together.
      const double counting = pooled[g].se_pct.value_or(std::nan(""));
      const double by_runs = jackknife[g].value_or(std::nan(""));
      const bool jackknife_larger = std::isfinite(by_runs) && !(by_runs < counting);
      cell.se_pct = jackknife_larger ? by_runs : counting;
      cell.se_basis = jackknife_larger ? "jackknife" : "counting";
      cell.ballistic_count = sum[g].ballistic;
      cell.n = static_cast<int64_t>(level.runs.size());
      out[{key.first, key.second, level.diameters[g]}] = cell;
    }
  }
  return out;
}

}  // namespace crosscut
