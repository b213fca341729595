// The sweep spec reader and planner (docs/sweeps.md), as the server runs it on every
// SubmitSweep: any bytes give a plan within the limits or an error.
#include <string>

#include "server/sweep_spec.h"
#include "tests/fuzz/fuzz_target.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  crosscut::SweepLimits limits;
  limits.max_jobs = 200;  // the server's cap, lowered so that a plan stays cheap
  (void)crosscut::PlanSweep(text, limits, "fuzz.yaml");
  return 0;
}
