// The 12 X-33 effectors and the control allocator (docs/design.md §6, issue 4 item 3).
//
// Effectiveness: column j of the 3x12 matrix B maps effector j's position to body
// torque (L, M, N): aerosurfaces qbar * moment_j [N m/rad] (effectiveness
// proportional to dynamic pressure), engine quadrants (thrust/4) * (r_j x d_j)
// [N m per unit differential throttle] (proportional to thrust).
//
// Allocator: weighted pseudo-inverse with saturation redistribution (the
// "redistributed pseudo-inverse"): delta = W B^T (B W B^T)^-1 tau on the free
// effectors; any that leave their reachable interval (position limits, and rate
// limit over one control period) are clamped and frozen, and the rest re-solve
// for the torque still missing, at most 12 passes. W = diag(half-range^2), so each
// effector is used in proportion to its travel. It knows the effectors' nominal
// effectiveness and an engine-out (power-pack-out), never a locked surface.
#pragma once

#include "thetad/verify/vehicle.hpp"

#include <Eigen/Dense>

namespace thetad::verify {

using EffectorVector = Eigen::Matrix<double, kNumEffectors, 1>;
using EffectivenessMatrix = Eigen::Matrix<double, 3, kNumEffectors>;

/// B at dynamic pressure qbar [Pa] and per-quadrant thrust [N]; `scale` multiplies
/// each column (dispersed effectiveness; ones for the allocator's model).
[[nodiscard]] EffectivenessMatrix effectiveness(const Vehicle& v, double qbar, double quadrant_thrust,
                                                const EffectorVector& scale) noexcept;

struct AllocationResult {
  int passes = 0;           ///< redistribution passes used (1 = unsaturated)
  int saturated = 0;        ///< effectors clamped at a bound
  Eigen::Vector3d achieved = Eigen::Vector3d::Zero();  ///< B * delta (allocator's own model)
};

/// Weighted pseudo-inverse with saturation redistribution; noexcept, allocation-free.
/// lo/hi: reachable interval per effector this cycle. delta: output positions.
[[nodiscard]] AllocationResult allocate(const EffectivenessMatrix& B, const Eigen::Vector3d& tau,
                                        const EffectorVector& lo, const EffectorVector& hi,
                                        const EffectorVector& weight, EffectorVector& delta) noexcept;

/// First-order-lag actuators with position and rate limits; an optional lock holds
/// an effector at a fixed position (the actuator ignores its command).
struct ActuatorBank {
  EffectorVector position = EffectorVector::Zero();
  EffectorVector lo = EffectorVector::Zero(), hi = EffectorVector::Zero(), rate = EffectorVector::Zero();
  EffectorVector lag = EffectorVector::Ones();  ///< time constants [s]
  Eigen::Matrix<bool, kNumEffectors, 1> locked = Eigen::Matrix<bool, kNumEffectors, 1>::Constant(false);
  EffectorVector lock_position = EffectorVector::Zero();
  /// Advances by h toward `command`; returns true if any effector is at a position
  /// or rate limit during the step.
  bool step(const EffectorVector& command, double h) noexcept;

 private:
  // exp(-h / lag_j), recomputed only when h or a time constant changed
  EffectorVector decay_ = EffectorVector::Zero();
  EffectorVector decay_lag_ = EffectorVector::Zero();
  double decay_h_ = -1.0;
};

}  // namespace thetad::verify
