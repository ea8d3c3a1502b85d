// Shared pieces of the benchmark binaries: allocation counters on a benchmark::State,
// and the peak-throughput benchmarks (registered in every binary so that achieved
// GFLOP/s can be put against the peak measured in the same run).
#pragma once

#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <vector>

#include "alloc_counter.hpp"
#include "peak_flops.hpp"

namespace thetad::bench {

/// Counts heap allocations between construction and finish(); reports them per iteration
/// as the counter "allocs_per_cycle".
class AllocationScope {
 public:
  AllocationScope() noexcept : start_(thetad::test::malloc_count()) {}
  void finish(benchmark::State& state) const {
    const double allocs = static_cast<double>(thetad::test::malloc_count() - start_);
    state.counters["allocs_per_cycle"] = benchmark::Counter(allocs, benchmark::Counter::kAvgIterations);
  }

 private:
  std::uint64_t start_;
};

/// Per-cycle latency samples (steady_clock around each cycle; its overhead, ~20-40 ns
/// on this VM, is included in every sample and in the manual iteration time). Keeps the
/// last kMax samples in preallocated storage (allocated before any AllocationScope), and
/// reports their median and 99th percentile as "p50_ns" and "p99_ns".
class CycleSamples {
 public:
  using Clock = std::chrono::steady_clock;
  static constexpr std::size_t kMax = 1u << 16;
  CycleSamples() : samples_(kMax, 0.0) {}
  /// Records one cycle and sets it as the iteration's manual time.
  void add(benchmark::State& state, Clock::time_point t0, Clock::time_point t1) noexcept {
    const double s = std::chrono::duration<double>(t1 - t0).count();
    state.SetIterationTime(s);
    samples_[count_ % kMax] = s * 1e9;
    ++count_;
  }
  void finish(benchmark::State& state) {
    const std::size_t m = std::min(count_, kMax);
    if (m == 0) return;
    auto first = samples_.begin(), last = samples_.begin() + static_cast<std::ptrdiff_t>(m);
    auto at = [&](double q) {
      auto it = first + static_cast<std::ptrdiff_t>(std::min(m - 1, static_cast<std::size_t>(q * static_cast<double>(m))));
      std::nth_element(first, it, last);
      return *it;
    };
    state.counters["p50_ns"] = at(0.50);
    state.counters["p99_ns"] = at(0.99);
  }

 private:
  std::vector<double> samples_;
  std::size_t count_ = 0;
};

/// Reports a fixed per-iteration flop count as "flops_per_cycle" and the achieved rate as
/// "flop_rate" (flop/s; the console shows it with k/M/G prefixes).
inline void report_flops(benchmark::State& state, std::uint64_t flops_per_iteration) {
  const double f = static_cast<double>(flops_per_iteration);
  state.counters["flops_per_cycle"] = benchmark::Counter(f);
  state.counters["flop_rate"] =
      benchmark::Counter(f * static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}

inline void peak_benchmark(benchmark::State& state, PeakKernel kernel) {
  if (!peak_kernel_supported(kernel)) {
    state.SkipWithError("CPU lacks this instruction set");
    return;
  }
  constexpr std::uint64_t kRepeats = 2000;
  double sink = 0.0;
  std::uint64_t flops = 0;
  for (auto _ : state) {
    flops = run_peak_kernel(kernel, kRepeats, sink);
    benchmark::DoNotOptimize(sink);
  }
  report_flops(state, flops);
}

/// Registers peak/baseline_sse2_mul_add, peak/avx2_fma, peak/avx512_fma.
inline void register_peak_benchmarks() {
  benchmark::RegisterBenchmark("peak/baseline_sse2_mul_add", peak_benchmark, PeakKernel::Baseline);
  benchmark::RegisterBenchmark("peak/avx2_fma", peak_benchmark, PeakKernel::Avx2Fma);
  benchmark::RegisterBenchmark("peak/avx512_fma", peak_benchmark, PeakKernel::Avx512Fma);
}

}  // namespace thetad::bench
