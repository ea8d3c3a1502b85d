// Rigid-body rotational truth model: attitude quaternion + body rates, time-varying
// inertia, fixed-step RK4 (docs/design.md §6).
//
// Conventions: q maps body to the launch (inertial, north-east-down) frame,
// v_launch = q * v_body; q-dot = 1/2 q (x) [0, omega]. Euler angles are the
// paper's 3-2-1 sequence (yaw psi, pitch theta, roll phi; R = Rz(psi) Ry(theta)
// Rx(phi)), whose kinematics are Eq. (23)-(24). Vertical at launch is theta = 90 deg.
//
// Dynamics (Euler's equation for a body whose inertia changes as propellant burns,
// jet damping neglected): d(I w)/dt = tau - w x (I w), i.e.
//     I w-dot = tau - w x (I w) - I-dot w.
// The controller's design model (Eq. 21) drops I-dot w; the truth keeps it.
#pragma once

#include "thetad/verify/effectors.hpp"

#include <Eigen/Dense>
#include <Eigen/Geometry>

namespace thetad::verify {

struct RigidBodyState {
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
  Eigen::Vector3d omega = Eigen::Vector3d::Zero();  ///< body rates, rad/s
};

/// Inertia at the start, middle and end of one RK4 step, and its (constant over
/// the step) rate of change.
struct InertiaSamples {
  Eigen::Matrix3d start = Eigen::Matrix3d::Identity();
  Eigen::Matrix3d mid = Eigen::Matrix3d::Identity();
  Eigen::Matrix3d end = Eigen::Matrix3d::Identity();
  Eigen::Matrix3d rate = Eigen::Matrix3d::Zero();
  static InertiaSamples constant(const Eigen::Matrix3d& I) { return {I, I, I, Eigen::Matrix3d::Zero()}; }
};

/// An inertia tensor factored once for the solves I x = r of every derivative
/// evaluation that uses it (RK4's two mid-step stages; the end of one step is the
/// start of the next). The vehicle's tensor has the plane-of-symmetry form
/// [Ixx 0 -Ixz; 0 Iyy 0; -Ixz 0 Izz]: then y = r_y / Iyy and the (x, z) pair by the
/// explicit 2x2 inverse (det = Ixx Izz - Ixz^2 > 0), ~15 flops; any other tensor
/// (or a non-positive pivot) uses LDLT. Fixed size: no heap allocation.
struct FactoredInertia {
  Eigen::Matrix3d I;
  FactoredInertia() noexcept { set(Eigen::Matrix3d::Identity()); }
  explicit FactoredInertia(const Eigen::Matrix3d& J) noexcept { set(J); }
  void set(const Eigen::Matrix3d& J) noexcept;
  /// x = I^-1 r.
  [[nodiscard]] Eigen::Vector3d solve(const Eigen::Vector3d& r) const noexcept {
    if (!symmetric_plane_) return ldlt_.solve(r);
    return {(I(2, 2) * r[0] - I(0, 2) * r[2]) * inv_det_, r[1] * inv_yy_, (I(0, 0) * r[2] - I(2, 0) * r[0]) * inv_det_};
  }

 private:
  bool symmetric_plane_ = false;
  double inv_yy_ = 0.0, inv_det_ = 0.0;
  Eigen::LDLT<Eigen::Matrix3d> ldlt_;
};

/// omega-dot from I w-dot = tau - w x (I w) - I-dot w.
[[nodiscard]] Eigen::Vector3d angular_acceleration(const Eigen::Matrix3d& I, const Eigen::Matrix3d& Idot,
                                                   const Eigen::Vector3d& omega, const Eigen::Vector3d& torque) noexcept;

/// One classical RK4 step of length h with the torque held (zero-order hold over
/// the step), then the quaternion renormalized. Cost: 4 derivative evaluations,
/// 3 3x3 solves. Global error O(h^4) for smooth I(t).
void rk4_step(RigidBodyState& s, const Eigen::Vector3d& torque, const InertiaSamples& inertia, double h) noexcept;
/// The same step with the inertia samples already factored (bit-identical result);
/// `rate` is I-dot over the step.
void rk4_step(RigidBodyState& s, const Eigen::Vector3d& torque, const FactoredInertia& start,
              const FactoredInertia& mid, const FactoredInertia& end, const Eigen::Matrix3d& rate, double h) noexcept;

/// 3-2-1 Euler angles [phi, theta, psi] of q (rad). theta in [-pi/2, pi/2]; at
/// exactly +-90 deg phi and psi are not individually defined (gimbal lock, Eq. 24
/// is singular) and the split returned is the one atan2 gives.
[[nodiscard]] Eigen::Vector3d euler_321(const Eigen::Quaterniond& q) noexcept;
/// Quaternion of 3-2-1 Euler angles [phi, theta, psi].
[[nodiscard]] Eigen::Quaterniond quaternion_from_euler_321(const Eigen::Vector3d& euler) noexcept;
/// Eq. (24): S(gamma) with gamma = [phi, theta, psi], gamma-dot = S omega (Eq. 23).
[[nodiscard]] Eigen::Matrix3d euler_rate_matrix(const Eigen::Vector3d& euler) noexcept;
/// Tracking error angles: the 3-2-1 angles of the error rotation q_c^-1 (x) q,
/// each in (-pi, pi]. Equals gamma - gamma_c to first order away from gimbal
/// lock and stays small and continuous near it (docs/design.md §5).
[[nodiscard]] Eigen::Vector3d error_angles(const Eigen::Quaterniond& q, const Eigen::Quaterniond& q_cmd) noexcept;

/// Air data of the truth state: what the aerodynamics (and the flight computer's
/// navigation) see.
struct AirData {
  double alpha = 0;     ///< angle of attack, rad
  double beta = 0;      ///< sideslip, rad
  double qbar = 0;      ///< dynamic pressure, Pa
  double mach = 0;
  double velocity = 0;  ///< relative (air) speed, m/s: the navigated velocity the PID schedules on
  double altitude = 0;  ///< m
};

/// A truth model of the ascent: the state a flight (flight.hpp) integrates between its
/// 50 Hz control samples. The flight owns the effectors, sensors, controller and the
/// observers; the truth owns the vehicle's physical state and its derivative. Each
/// implementation says what its state is (the rotational truth, rotational_truth.hpp:
/// attitude and rates, the translation read from the vehicle's trajectory table; a 6-DOF
/// truth adds position, velocity and mass). All members are noexcept and allocation-free.
class TruthModel {
 public:
  virtual ~TruthModel() = default;
  /// Flight time of the state, s.
  [[nodiscard]] virtual double time() const noexcept = 0;
  /// Attitude (body to launch frame) and body rates: what the sensors measure.
  [[nodiscard]] virtual const RigidBodyState& body() const noexcept = 0;
  /// Air data at the current state.
  [[nodiscard]] virtual AirData air_data() const noexcept = 0;
  /// Thrust of the four engine quadrants at full throttle at the current state, N (what the
  /// allocator scales its engine columns by).
  [[nodiscard]] virtual double full_thrust() const noexcept = 0;
  /// The inertia the flight computer believes at the current state: nominal, never dispersed.
  [[nodiscard]] virtual Eigen::Matrix3d believed_inertia() const noexcept = 0;
  /// True once main-engine cutoff is reached (the flight ends).
  [[nodiscard]] virtual bool cutoff() const noexcept = 0;
  /// The commanded attitude of this control period (a truth that flies the nominal path
  /// along the commanded body x axis reads it; one that integrates its velocity does not).
  virtual void set_commanded_attitude(const Eigen::Quaterniond& q_cmd) noexcept = 0;
  /// One integration step of length h from time(), the engines at `throttle`, the effectors
  /// held at `position` (zero-order hold); time() advances by h: after k steps it is k h,
  /// one rounding, not the running sum (21000 steps of 5 ms are 105 s exactly, where the sum
  /// reads 104.99999999998 s and an event at 105 s would start a step late). A flight's
  /// steps have one length. Returns the body torque the
  /// effectors produced, N m.
  [[nodiscard]] virtual Eigen::Vector3d step(double h, double throttle, const EffectorVector& position) noexcept = 0;
};

}  // namespace thetad::verify
