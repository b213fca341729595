#pragma once
#include <string>

#include "client/table.h"

namespace crosscut {

struct BenchOptions {
  std::string problem = "20k";   // 20k | 80k
  int threads = 2;
  int runs = 3;
  std::string model = "bench";   // bench (LIGGGHTS' law) | paper
  std::string liggghts = "auto"; // auto | off
  int64_t settle_steps = 5000;
  int64_t timed_steps = 10000;
  bool trajectory = true;
  Format format = Format::kTable;
};

// `crosscut bench`: runs crosscut (and LIGGGHTS where installed) interleaved.
int RunBench(const BenchOptions& options, const std::string& self_path);
// The child process of one timed crosscut run; prints one JSON line.
int RunBenchChild(const BenchOptions& options);

}  // namespace crosscut
