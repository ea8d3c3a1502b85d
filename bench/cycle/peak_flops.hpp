// Peak floating-point throughput of this machine, measured (not looked up), so the θ-D
// cycle's achieved GFLOP/s can be put against it. Three kernels of independent multiply-add
// chains, each doing `x = x*a + b` on many independent registers:
//   * baseline: the ISA the Release build targets (no -march: x86-64 SSE2, 2 doubles per
//     instruction, separate mulpd + addpd since SSE2 has no fused multiply-add);
//   * avx2_fma: 4 doubles per vfmadd (compiled with a target attribute, run only if the CPU
//     has AVX2+FMA);
//   * avx512_fma: 8 doubles per vfmadd (run only if the CPU has AVX-512F).
// The machine's FMA peak is the largest of these. 2 flops per multiply-add.
#pragma once

#include <cstdint>

namespace thetad::bench {

enum class PeakKernel { Baseline, Avx2Fma, Avx512Fma };

/// Whether the running CPU can execute `kernel`.
[[nodiscard]] bool peak_kernel_supported(PeakKernel kernel) noexcept;

/// Runs `repeats` rounds of the kernel; returns the number of flops performed.
/// The result of the arithmetic is written to `sink` so it cannot be optimized away.
std::uint64_t run_peak_kernel(PeakKernel kernel, std::uint64_t repeats, double& sink) noexcept;

}  // namespace thetad::bench
