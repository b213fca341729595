#pragma once
#include <unistd.h>

#include <chrono>
#include <iostream>
#include <string>

#include "fmt/format.h"
#include "spdlog/spdlog.h"

namespace crosscut {

// A one-line progress bar on stderr for long runs; off a terminal (CI, workers, logs) a
// log line at every tenth instead.
class ProgressBar {
 public:
  explicit ProgressBar(std::string label) : label_(std::move(label)), tty_(isatty(STDERR_FILENO)) {}
  void Update(double fraction) {
    if (!tty_) {
      const int tenth = static_cast<int>(fraction * 10.0);
      if (tenth > logged_tenth_ && tenth < 10) {
        logged_tenth_ = tenth;
        const double elapsed =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
        spdlog::info("{}: {} % after {:.0f} s, about {:.0f} s to go", label_, 10 * tenth, elapsed,
                     elapsed * (1.0 - fraction) / fraction);
      }
      return;
    }
    const int filled = static_cast<int>(fraction * 40);
    const double elapsed =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    const double eta = fraction > 0.0 ? elapsed * (1.0 - fraction) / fraction : 0.0;
    std::cerr << fmt::format("\r{} [{}{}] {:5.1f} %  elapsed {:.0f} s  ETA {:.0f} s", label_,
                             std::string(filled, '#'), std::string(40 - filled, '.'),
                             100 * fraction, elapsed, eta)
              << std::flush;
  }
  // A run that ends early (the cutter's drain, a bed that came to rest) ends the bar there:
  // say so, or its last line reads as a run stopped at 80 %.
  ~ProgressBar() {
    const double elapsed =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    if (tty_) {
      std::cerr << fmt::format("\r{}: ended after {:.0f} s{}\n", label_, elapsed,
                               std::string(60, ' '));
    } else {
      spdlog::info("{}: ended after {:.0f} s", label_, elapsed);
    }
  }

 private:
  std::string label_;
  bool tty_;
  int logged_tenth_ = 0;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
};

}  // namespace crosscut
