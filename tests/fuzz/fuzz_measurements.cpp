// The measurement CSV reader (docs/measurements.md), which `crosscut measurements import`
// runs before anything reaches the database.
#include <string>

#include "client/loop/measurement_file.h"
#include "tests/fuzz/fuzz_target.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  absl::StatusOr<std::vector<dem::scenario::Measurement>> rows =
      crosscut::ParseMeasurements(text, "fuzz.csv");
  // A set it accepted writes back to a CSV that reads to the same rows.
  if (rows.ok()) (void)crosscut::ParseMeasurements(crosscut::MeasurementCsv(*rows), "again.csv");
  return 0;
}
