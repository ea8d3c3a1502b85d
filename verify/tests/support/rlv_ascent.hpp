// A synthetic RLV ascent sweep shared by the SDRE-variant tests and the per-cycle
// benchmarks: the commanded pitch falls from
// 90° at launch to ~23° at 187.5 s (θc = 20° + 70°·e^{−t/70 s}), with attitude errors of
// ~1°, body rates of ~0.5°/s and integral errors as slow sinusoids, and an inertia that
// shrinks linearly by 45% (orders of magnitude of data/vehicle/x33_synthetic.toml).
// 50 Hz control cycles (docs/design.md §6).
#pragma once

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "thetad/rlv_model.hpp"

namespace thetad::test {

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

}  // namespace thetad::test
