#include "thetad/verify/effectors.hpp"

#include <algorithm>
#include <cmath>

namespace thetad::verify {

EffectivenessMatrix effectiveness(const Vehicle& v, double qbar, double quadrant_thrust,
                                  const EffectorVector& scale) noexcept {
  // Columns 0..7 are the aerosurfaces, 8..11 the engines (the Effector order; the
  // loader enforces kind = surface / engine by index).
  EffectivenessMatrix B;
  for (int j = 0; j < kNumAeroSurfaces; ++j) B.col(j) = (qbar * scale[j]) * v.effectors[static_cast<std::size_t>(j)].moment;
  for (int j = kNumAeroSurfaces; j < kNumEffectors; ++j) {
    B.col(j) = (quadrant_thrust * scale[j]) * v.effectors[static_cast<std::size_t>(j)].moment;
  }
  return B;
}

AllocationResult allocate(const EffectivenessMatrix& B, const Eigen::Vector3d& tau, const EffectorVector& lo,
                          const EffectorVector& hi, const EffectorVector& weight, EffectorVector& delta) noexcept {
  AllocationResult res;
  Eigen::Matrix<bool, kNumEffectors, 1> frozen = Eigen::Matrix<bool, kNumEffectors, 1>::Constant(false);
  delta.setZero();
  // Start from the centre of the reachable interval when 0 is not reachable
  // (rate limits): the frozen ones are then clamped on the first pass.
  for (int pass = 1; pass <= kNumEffectors; ++pass) {
    res.passes = pass;
    // residual torque for the free effectors
    Eigen::Vector3d r = tau;
    EffectorVector w = weight;
    for (int j = 0; j < kNumEffectors; ++j) {
      if (frozen[j]) {
        r -= B.col(j) * delta[j];
        w[j] = 0.0;
      }
    }
    const EffectivenessMatrix BW = B * w.asDiagonal();
    Eigen::Matrix3d M = BW * B.transpose();
    // Tikhonov floor: keeps the solve finite when the free set loses rank (e.g.
    // qbar = 0 and few engines left); relative to the matrix scale.
    const double floor = 1e-10 * std::max(M.trace(), 1e-300);
    M.diagonal().array() += floor;
    const Eigen::Vector3d lambda = M.ldlt().solve(r);
    const EffectorVector free_delta = BW.transpose() * lambda;
    bool violated = false;
    for (int j = 0; j < kNumEffectors; ++j) {
      if (frozen[j]) continue;
      delta[j] = free_delta[j];
    }
    // freeze every violator at its bound
    for (int j = 0; j < kNumEffectors; ++j) {
      if (frozen[j]) continue;
      if (delta[j] > hi[j]) {
        delta[j] = hi[j];
        frozen[j] = true;
        violated = true;
      } else if (delta[j] < lo[j]) {
        delta[j] = lo[j];
        frozen[j] = true;
        violated = true;
      }
    }
    if (!violated) break;
    if (frozen.all()) break;
  }
  for (int j = 0; j < kNumEffectors; ++j) {
    delta[j] = std::clamp(delta[j], lo[j], hi[j]);
    if (delta[j] <= lo[j] || delta[j] >= hi[j]) {
      if (hi[j] > lo[j]) ++res.saturated;
    }
  }
  res.achieved = B * delta;
  return res;
}

bool ActuatorBank::step(const EffectorVector& command, double h) noexcept {
  if (h != decay_h_ || lag != decay_lag_) {
    for (int j = 0; j < kNumEffectors; ++j) decay_[j] = std::exp(-h / lag[j]);
    decay_h_ = h;
    decay_lag_ = lag;
  }
  // Element-wise and branch-free (this runs every integration step): for finite inputs
  // and lo <= hi, max/min equal std::clamp and the comparisons below the branches of a
  // per-effector loop.
  using Array = Eigen::Array<double, kNumEffectors, 1>;
  const Array lo_a = lo.array(), hi_a = hi.array(), pos = position.array();
  const Array c = command.array().max(lo_a).min(hi_a);
  // exact first-order-lag response over h, then the rate limit
  const Array d0 = (c + (pos - c) * decay_.array()) - pos;
  const Array dmax = rate.array() * h;
  const Array d = d0.min(dmax).max(-dmax);
  const Array next = (pos + d).max(lo_a).min(hi_a);
  // a locked effector holds its lock position and is not counted as limited
  const bool limited =
      ((c != command.array() || d0 > dmax || d0 < -dmax) && !locked.array()).any();
  position = locked.select(lock_position, next.matrix());
  return limited;
}

}  // namespace thetad::verify
