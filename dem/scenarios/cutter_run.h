#pragma once
// One run of the cutter scenario, behind RunCutter (which may need two, see there).
#include <functional>

#include "absl/status/statusor.h"
#include "dem/scenarios/cutter.h"

namespace dem::scenario {

// One run with the cutter parked `park_offset_m` further upstream than the flap's edge
// suggests. If the pilot finds the stream too far upstream for the cutter to reach full
// speed before it, the run stops there and says by how much (`*park_shortfall_m`).
absl::StatusOr<CutterResult> RunCutterParked(const CutterParams& params,
                                             const std::function<void(double)>& progress,
                                             double park_offset_m, double* park_shortfall_m);

}  // namespace dem::scenario
