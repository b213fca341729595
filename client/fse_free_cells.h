#pragma once
// Eq. 1 without the fundamental sampling error (dem/scenarios/fse_free.h) per level and
// size group of a sweep, from its done jobs' mouth counts: the estimator of the level's
// summed counts, with the larger of its counting SE and (3 runs or more) its delete-one-run
// jackknife SE. The table's CSV and JSON and the text table read it here.
#include <map>
#include <string>
#include <tuple>

#include "crosscut.pb.h"

namespace crosscut {

struct FseFreeCell {
  double pct = 0.0, se_pct = 0.0;  // NaN where undefined (no ballistic particle; no count)
  std::string se_basis;            // the larger: "jackknife" (3 runs or more) or "counting"
  int64_t ballistic_count = 0;     // summed over the level's runs
  int64_t n = 0;                   // runs
};

// Keyed as the extraction table's cells: parameter, level, ore diameter (mm). A level
// whose jobs were reported before the fed mass was kept (schema 5) has no cell.
using FseFreeKey = std::tuple<std::string, std::string, double>;
std::map<FseFreeKey, FseFreeCell> FseFreeByLevel(const v1::JobList& jobs);

}  // namespace crosscut
