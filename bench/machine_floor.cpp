// What this machine can do at best, for the kernel's floor estimate (docs/performance.md,
// "Where a step goes"): the streaming bandwidth (a triad a[i] = b[i] + s c[i] over
// working sets from L2-sized to far beyond the last-level cache) and the peak double-
// precision flop rate (independent fused multiply-adds in as wide registers as the
// compiler is allowed). One thread per core, as the kernel runs.
//   crosscut_machine_floor [--threads N]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <thread>
#include <vector>

namespace {

using Clock = std::chrono::steady_clock;

// Bytes moved per second by `threads` threads, each on its own arrays of `bytes_each` in
// total (three arrays: two read, one written), best of several repeats.
double TriadBandwidth(size_t bytes_each, int threads) {
  const size_t n = bytes_each / (3 * sizeof(double));
  std::vector<std::vector<double>> a(threads), b(threads), c(threads);
  for (int t = 0; t < threads; ++t) {
    a[t].assign(n, 0.0);
    b[t].assign(n, 1.0);
    c[t].assign(n, 2.0);
  }
  const int sweeps = static_cast<int>(std::max<size_t>(4, (size_t{1} << 31) / bytes_each));
  double best = 0.0;
  for (int repeat = 0; repeat < 5; ++repeat) {
    const auto start = Clock::now();
    std::vector<std::thread> pool;
    for (int t = 0; t < threads; ++t) {
      pool.emplace_back([&, t] {
        double* __restrict x = a[t].data();
        const double* __restrict y = b[t].data();
        const double* __restrict z = c[t].data();
        for (int s = 0; s < sweeps; ++s) {
          for (size_t i = 0; i < n; ++i) x[i] = y[i] + 0.5 * z[i];
          // Keeps the compiler from folding the sweeps into one.
          asm volatile("" : : "r"(x) : "memory");
        }
      });
    }
    for (std::thread& p : pool) p.join();
    const double seconds = std::chrono::duration<double>(Clock::now() - start).count();
    best = std::max(best, 3.0 * n * sizeof(double) * sweeps * threads / seconds);
  }
  return best;
}

// Double-precision flops per second: 16 independent accumulators of 8 lanes (as many as
// the target's vectors hold; the compiler vectorises the lanes), 2 flops per fused
// multiply-add.
double PeakFlops(int threads) {
  constexpr int kChains = 16, kLanes = 8;
  const long iterations = 200'000'000 / kChains;
  double best = 0.0;
  for (int repeat = 0; repeat < 3; ++repeat) {
    std::vector<double> sink(threads);
    const auto start = Clock::now();
    std::vector<std::thread> pool;
    for (int t = 0; t < threads; ++t) {
      pool.emplace_back([&, t] {
        double acc[kChains][kLanes];
        for (int c = 0; c < kChains; ++c)
          for (int l = 0; l < kLanes; ++l) acc[c][l] = 1.0 + 1e-9 * (c * kLanes + l);
        const double m = 0.999999999, k = 1e-9;
        for (long i = 0; i < iterations; ++i) {
          for (int c = 0; c < kChains; ++c)
            for (int l = 0; l < kLanes; ++l) acc[c][l] = acc[c][l] * m + k;
          asm volatile("" : : "r"(&acc[0][0]) : "memory");
        }
        double s = 0.0;
        for (int c = 0; c < kChains; ++c)
          for (int l = 0; l < kLanes; ++l) s += acc[c][l];
        sink[t] = s;
      });
    }
    for (std::thread& p : pool) p.join();
    const double seconds = std::chrono::duration<double>(Clock::now() - start).count();
    best = std::max(best, 2.0 * kChains * kLanes * iterations * threads / seconds);
    if (sink[0] == 0.0) std::printf("\n");  // uses the result
  }
  return best;
}

}  // namespace

int main(int argc, char** argv) {
  int threads = 2;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--threads") == 0 && i + 1 < argc) {
      threads = std::atoi(argv[++i]);
    } else {
      std::fprintf(stderr, "crosscut_machine_floor: unknown option %s (allowed: --threads N)\n",
                   argv[i]);
      return 2;
    }
  }
  if (threads < 1 || threads > 256) {
    std::fprintf(stderr, "crosscut_machine_floor: --threads %d must be in [1, 256]\n", threads);
    return 2;
  }
  std::printf("threads %d\n", threads);
  for (size_t mib : {1, 4, 16, 32, 64, 256, 1024}) {
    const double bw = TriadBandwidth(mib << 20, threads);
    std::printf("triad, %5zu MiB a thread: %7.1f GB/s\n", mib, bw / 1e9);
  }
  std::printf("peak fused multiply-add: %7.1f GFLOP/s (double)\n", PeakFlops(threads) / 1e9);
  return 0;
}
