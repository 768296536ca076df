// This machine's scalar double-precision peak, the denominator of the explicit step's flop bound
// (flop_bound.hpp; BM_ExplicitKernels, BM_ExplicitRunStep and BM_Step/central_difference in
// bm_step.cpp report their time over it as x_flop_bound, and the peak they used as peak_gflops).
// Counter gflops.
#include <benchmark/benchmark.h>

#include <time.h>

#include <algorithm>
#include <array>

#include "flop_bound.hpp"

namespace para::bench {
namespace {

constexpr int kChains = 14, kRounds = 1000;

/// kRounds rounds of x ← x·m + c on each of kChains chains: 2 kChains kRounds operations.
[[gnu::noinline]] double chains(double seed) {
  std::array<double, kChains> x;
#pragma GCC unroll 14
  for (int k = 0; k < kChains; ++k) x[k] = seed + 0.01 * k;
  const double m = 0.999999, c = 1e-7;
  for (int r = 0; r < kRounds; ++r) {
#pragma GCC unroll 14
    for (int k = 0; k < kChains; ++k) {
      x[k] = x[k] * m + c;
      asm volatile("" : "+x"(x[k]));  // one scalar register per chain: no packing, no folding
    }
  }
  double s = 0;
  for (double v : x) s += v;
  return s;
}

constexpr double kChainFlops = 2.0 * kChains * kRounds;

double thread_cpu_seconds() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

void BM_ScalarPeak(benchmark::State& st) {
  double seed = 1.0;
  for (auto _ : st) {
    seed = chains(seed) * 1e-3;
    benchmark::DoNotOptimize(seed);
  }
  st.counters["gflops"] =
      benchmark::Counter(kChainFlops * 1e-9, benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_ScalarPeak);

}  // namespace

double scalar_peak_flops() {
  static const double peak = [] {
    double best = 0, seed = 1.0;
    for (int trial = 0; trial < 5; ++trial) {
      const int calls = 2000;  // ≈ 5 ms at 10 GFLOP/s
      const double t0 = thread_cpu_seconds();
      for (int i = 0; i < calls; ++i) seed = chains(seed) * 1e-3;
      const double s = thread_cpu_seconds() - t0;
      benchmark::DoNotOptimize(seed);
      best = std::max(best, calls * kChainFlops / s);
    }
    return best;
  }();
  return peak;
}

}  // namespace para::bench
