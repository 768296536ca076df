// This machine's scalar double-precision peak, the denominator of the explicit step's flop bound
// (flop_bound.hpp; BM_ExplicitKernels, BM_ExplicitRunStep and BM_Step/central_difference in
// bm_step.cpp report their time over it as x_flop_bound, and the peak they used as peak_gflops).
// Counter gflops.
#include <benchmark/benchmark.h>

#include <time.h>

#include <algorithm>

#include "flop_bound.hpp"

namespace para::bench {
namespace {

constexpr int kChains = 14, kRounds = 1000;

/// kRounds rounds of x ← x·m + c on each of kChains chains: 2 kChains kRounds operations. The
/// chains are named scalars, not an array: GCC keeps an array in memory across the asm barriers,
/// and a store and a load in every chain measured 6.8 instead of 14.2 GFLOP/s here.
[[gnu::noinline]] double chains(double seed) {
  double x0 = seed, x1 = seed + 0.01, x2 = seed + 0.02, x3 = seed + 0.03, x4 = seed + 0.04, x5 = seed + 0.05,
         x6 = seed + 0.06, x7 = seed + 0.07, x8 = seed + 0.08, x9 = seed + 0.09, x10 = seed + 0.10,
         x11 = seed + 0.11, x12 = seed + 0.12, x13 = seed + 0.13;
  const double m = 0.999999, c = 1e-7;
  // One scalar register per chain (the empty asm): no packing into SIMD, no folding of the loop.
#define PARA_CHAIN_STEP(v)      \
  do {                          \
    v = v * m + c;              \
    asm volatile("" : "+x"(v)); \
  } while (false)
  for (int r = 0; r < kRounds; ++r) {
    PARA_CHAIN_STEP(x0);
    PARA_CHAIN_STEP(x1);
    PARA_CHAIN_STEP(x2);
    PARA_CHAIN_STEP(x3);
    PARA_CHAIN_STEP(x4);
    PARA_CHAIN_STEP(x5);
    PARA_CHAIN_STEP(x6);
    PARA_CHAIN_STEP(x7);
    PARA_CHAIN_STEP(x8);
    PARA_CHAIN_STEP(x9);
    PARA_CHAIN_STEP(x10);
    PARA_CHAIN_STEP(x11);
    PARA_CHAIN_STEP(x12);
    PARA_CHAIN_STEP(x13);
  }
#undef PARA_CHAIN_STEP
  return x0 + x1 + x2 + x3 + x4 + x5 + x6 + x7 + x8 + x9 + x10 + x11 + x12 + x13;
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
