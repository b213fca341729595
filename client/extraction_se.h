#pragma once
// The standard error beside every extraction of a sweep's table: the replicates'
// sd / sqrt(n). A level of one run has none: a single run's own spread is unknown, and the
// Poisson counting error is no stand-in for it (the simulated feed is stratified, so runs
// differ by 0.1 to 0.8 of it: docs/cutter.md). The table, its JSON and the report's error
// bars read it here.
#include <string>
#include <vector>

#include "crosscut.pb.h"

namespace crosscut {

// One per cell of `table`, in its order; NaN where the level has fewer than two runs.
std::vector<double> ExtractionStandardErrors(const v1::ExtractionTable& table);

}  // namespace crosscut
