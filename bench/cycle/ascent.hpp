// The representative ascent states and cycle sequences of the per-cycle benchmarks, on
// the synthetic RLV ascent sweep shared with the SDRE-variant tests
// (verify/tests/support/rlv_ascent.hpp: commanded pitch 90° at launch to ~23° at 187.5 s,
// ~1° attitude errors, ~0.5°/s rates, inertia shrinking by 45%; 50 Hz cycles, docs/design.md §6).
#pragma once

#include <array>
#include <cstddef>

#include "rlv_ascent.hpp"

namespace thetad::bench {
using thetad::test::apply_sample;
using thetad::test::ascent_sample;
using thetad::test::AscentSample;
}  // namespace thetad::bench

namespace thetad::bench {

/// The representative ascent states of the benchmarks.
struct AscentPoint {
  const char* name;
  double t;  // s
};
inline constexpr AscentPoint kAscentPoints[] = {
    {"launch", 1.0},   // θ ≈ 89°: the guarded near-vertical attitude
    {"max_q", 60.0},   // θ ≈ 50°: near maximum dynamic pressure (~60 s)
    {"late", 180.0},   // θ ≈ 25°: late ascent, inertia down 43%
};

/// kCycles consecutive 50 Hz control cycles around t0, visited forward then backward
/// (a triangle wave) so that every cycle's predecessor is one control period away, as it
/// is in flight -- this is what the warm-started Newton–Kleinman variant sees.
inline constexpr int kCycles = 64;
inline std::array<AscentSample, 2 * kCycles> cycle_sequence(double t0) {
  std::array<AscentSample, 2 * kCycles> seq;
  for (int k = 0; k < kCycles; ++k) {
    seq[static_cast<std::size_t>(k)] = ascent_sample(t0 + 0.02 * k);
    seq[static_cast<std::size_t>(2 * kCycles - 1 - k)] = seq[static_cast<std::size_t>(k)];
  }
  return seq;
}

}  // namespace thetad::bench
