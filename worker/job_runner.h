#pragma once
// Where a leased job's proto meets the DEM scenarios: JobSpec in, JobResult out.
#include <functional>

#include "absl/status/statusor.h"
#include "crosscut.pb.h"

namespace crosscut {

// Thrown by a progress callback to stop a running job (its lease is gone, the worker is
// shutting down); RunJob lets it through, nothing else throws.
struct JobAborted {
  std::string reason;
};

absl::StatusOr<v1::JobResult> RunJob(const v1::JobSpec& spec, int threads,
                                     const std::function<void(double)>& progress);

}  // namespace crosscut
