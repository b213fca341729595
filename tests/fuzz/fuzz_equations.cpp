// The calibration's equations file and goals file readers (docs/calibration.md).
#include <string>

#include "client/analysis/equations.h"
#include "tests/fuzz/fuzz_target.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  absl::StatusOr<crosscut::analysis::CalibrationProblem> problem =
      crosscut::analysis::ParseCalibrationProblem(text, "fuzz.yaml");
  if (problem.ok()) {
    // What the calibration then does with a problem it accepted.
    (void)problem->Symbols();
    (void)problem->Ranges();
    (void)problem->Goals();
  }
  (void)crosscut::analysis::ParseGoals(text, "fuzz.yaml");
  (void)crosscut::analysis::ParseGoals(text, "fuzz.yaml", {"repose_angle_deg", "shear_angle_deg"});
  return 0;
}
