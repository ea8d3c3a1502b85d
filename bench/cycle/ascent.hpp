// A synthetic RLV ascent sweep for the per-cycle benchmarks (the same profile as
// verify/tests/sdre_variants/ascent.hpp): the commanded pitch falls from
// 90° at launch to ~23° at 187.5 s (θc = 20° + 70°·e^{−t/70 s}), with attitude errors of
// ~1°, body rates of ~0.5°/s and integral errors as slow sinusoids, and an inertia that
// shrinks linearly by 45% (orders of magnitude of data/vehicle/x33_synthetic.toml).
// 50 Hz control cycles (DESIGN §6).
#pragma once

#include <Eigen/Core>

#include <algorithm>
#include <array>
#include <cstddef>
#include <cmath>
#include <numbers>

#include "thetad/rlv_model.hpp"

namespace thetad::bench {

struct AscentSample {
  double t;
  Eigen::Vector3d sensed_attitude;  // rad
  Eigen::Matrix3d inertia;
  Eigen::Matrix<double, 9, 1> x;
};

inline AscentSample ascent_sample(double t) {
  constexpr double deg = std::numbers::pi / 180.0;
  AscentSample s;
  s.t = t;
  const double theta_c = (20.0 + 70.0 * std::exp(-t / 70.0)) * deg;
  const Eigen::Vector3d err(1.0 * std::sin(0.7 * t) * deg, 0.8 * std::sin(0.5 * t + 1.0) * deg,
                            1.2 * std::sin(0.3 * t + 2.0) * deg);
  const Eigen::Vector3d omega(0.5 * std::cos(0.9 * t) * deg, 0.4 * std::cos(0.6 * t) * deg,
                              0.6 * std::cos(0.4 * t) * deg);
  const Eigen::Vector3d integral(0.5 * std::sin(0.2 * t) * deg, 0.3 * std::sin(0.25 * t) * deg,
                                 0.4 * std::sin(0.15 * t) * deg);
  s.sensed_attitude = Eigen::Vector3d(0.0, theta_c, 0.0) + err;
  s.sensed_attitude(1) = std::min(s.sensed_attitude(1), 90.0 * deg);  // 3-2-1 pitch ≤ 90°
  const double shrink = 1.0 - 0.45 * std::min(t, 187.5) / 187.5;
  s.inertia << 1.6e6, 0.0, -1.0e5, 0.0, 4.0e6, 0.0, -1.0e5, 0.0, 4.6e6;
  s.inertia *= shrink;
  s.x = thetad::rlv_state(integral, omega, err);
  return s;
}

template <class Controller>
void apply_sample(Controller& c, const AscentSample& s) {
  c.model().set_inertia(s.inertia);
  c.model().set_sensed_attitude(s.sensed_attitude);
}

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
