#include "peak_flops.hpp"

#include <immintrin.h>

namespace thetad::bench {
namespace {

// 12 chains: more than FMA pipes × latency (2 × 4 on current x86 cores) and, with the two
// constants, still within the 16 xmm/ymm registers so nothing spills.
constexpr int kChains = 12;
constexpr int kInner = 64;      // multiply-adds per chain per round

// Baseline ISA: GCC vector extension, 2 doubles (SSE2 register width).
using v2d = double __attribute__((vector_size(16)));

std::uint64_t baseline(std::uint64_t repeats, double& sink) noexcept {
  v2d x[kChains];
  for (int c = 0; c < kChains; ++c) x[c] = v2d{1.0 + 1e-3 * c, 1.0 - 1e-3 * c};
  const v2d a = {0.999999, 0.999999}, b = {1e-6, 1e-6};
  for (std::uint64_t r = 0; r < repeats; ++r) {
    for (int i = 0; i < kInner; ++i) {
      for (int c = 0; c < kChains; ++c) x[c] = x[c] * a + b;
    }
    __asm__ volatile("" : : : "memory");
  }
  v2d s = x[0];
  for (int c = 1; c < kChains; ++c) s += x[c];
  sink = s[0] + s[1];
  return repeats * kInner * kChains * 2ull * 2ull;
}

__attribute__((target("avx2,fma"))) std::uint64_t avx2_fma(std::uint64_t repeats, double& sink) noexcept {
  __m256d x[kChains];
  for (int c = 0; c < kChains; ++c) x[c] = _mm256_set1_pd(1.0 + 1e-3 * c);
  const __m256d a = _mm256_set1_pd(0.999999), b = _mm256_set1_pd(1e-6);
  for (std::uint64_t r = 0; r < repeats; ++r) {
    for (int i = 0; i < kInner; ++i) {
      for (int c = 0; c < kChains; ++c) x[c] = _mm256_fmadd_pd(x[c], a, b);
    }
    __asm__ volatile("" : : : "memory");
  }
  __m256d s = x[0];
  for (int c = 1; c < kChains; ++c) s = _mm256_add_pd(s, x[c]);
  alignas(32) double out[4];
  _mm256_store_pd(out, s);
  sink = out[0] + out[1] + out[2] + out[3];
  return repeats * kInner * kChains * 4ull * 2ull;
}

__attribute__((target("avx512f"))) std::uint64_t avx512_fma(std::uint64_t repeats, double& sink) noexcept {
  __m512d x[kChains];
  for (int c = 0; c < kChains; ++c) x[c] = _mm512_set1_pd(1.0 + 1e-3 * c);
  const __m512d a = _mm512_set1_pd(0.999999), b = _mm512_set1_pd(1e-6);
  for (std::uint64_t r = 0; r < repeats; ++r) {
    for (int i = 0; i < kInner; ++i) {
      for (int c = 0; c < kChains; ++c) x[c] = _mm512_fmadd_pd(x[c], a, b);
    }
    __asm__ volatile("" : : : "memory");
  }
  __m512d s = x[0];
  for (int c = 1; c < kChains; ++c) s = _mm512_add_pd(s, x[c]);
  alignas(64) double out[8];
  _mm512_store_pd(out, s);
  sink = out[0] + out[1] + out[2] + out[3] + out[4] + out[5] + out[6] + out[7];
  return repeats * kInner * kChains * 8ull * 2ull;
}

}  // namespace

bool peak_kernel_supported(PeakKernel kernel) noexcept {
  switch (kernel) {
    case PeakKernel::Baseline: return true;
    case PeakKernel::Avx2Fma: return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
    case PeakKernel::Avx512Fma: return __builtin_cpu_supports("avx512f");
  }
  return false;
}

std::uint64_t run_peak_kernel(PeakKernel kernel, std::uint64_t repeats, double& sink) noexcept {
  switch (kernel) {
    case PeakKernel::Baseline: return baseline(repeats, sink);
    case PeakKernel::Avx2Fma: return avx2_fma(repeats, sink);
    case PeakKernel::Avx512Fma: return avx512_fma(repeats, sink);
  }
  return 0;
}

}  // namespace thetad::bench
