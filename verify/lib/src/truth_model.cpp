#include "thetad/verify/truth_model.hpp"

#include <algorithm>
#include <cmath>

namespace thetad::verify {

namespace {

inline Eigen::Vector3d angular_acceleration(const FactoredInertia& I, const Eigen::Matrix3d& Idot,
                                            const Eigen::Vector3d& omega, const Eigen::Vector3d& torque) noexcept {
  const Eigen::Vector3d h = I.I * omega;
  const Eigen::Vector3d rhs = torque - omega.cross(h) - Idot * omega;
  return I.solve(rhs);
}

}  // namespace

void FactoredInertia::set(const Eigen::Matrix3d& J) noexcept {
  I = J;
  const double det = J(0, 0) * J(2, 2) - J(0, 2) * J(2, 0);
  symmetric_plane_ = J(0, 1) == 0.0 && J(1, 0) == 0.0 && J(1, 2) == 0.0 && J(2, 1) == 0.0 && J(0, 2) == J(2, 0) &&
                     J(1, 1) > 0.0 && J(0, 0) > 0.0 && det > 0.0;
  if (symmetric_plane_) {
    inv_yy_ = 1.0 / J(1, 1);
    inv_det_ = 1.0 / det;
  } else {
    ldlt_.compute(J);
  }
}

Eigen::Vector3d angular_acceleration(const Eigen::Matrix3d& I, const Eigen::Matrix3d& Idot,
                                     const Eigen::Vector3d& omega, const Eigen::Vector3d& torque) noexcept {
  // I is symmetric positive definite: LDLT on a fixed-size 3x3 does not allocate.
  return angular_acceleration(FactoredInertia(I), Idot, omega, torque);
}

namespace {

struct Deriv {
  Eigen::Vector4d qdot;  // (w, x, y, z)
  Eigen::Vector3d wdot;
};

inline Eigen::Vector4d qcoeffs(const Eigen::Quaterniond& q) { return {q.w(), q.x(), q.y(), q.z()}; }

inline Eigen::Vector4d quat_rate(const Eigen::Vector4d& q, const Eigen::Vector3d& w) {
  // q-dot = 1/2 q (x) [0, w]
  const double qw = q[0], qx = q[1], qy = q[2], qz = q[3];
  return 0.5 * Eigen::Vector4d(-qx * w[0] - qy * w[1] - qz * w[2],
                               qw * w[0] + qy * w[2] - qz * w[1],
                               qw * w[1] + qz * w[0] - qx * w[2],
                               qw * w[2] + qx * w[1] - qy * w[0]);
}

inline Deriv deriv(const Eigen::Vector4d& q, const Eigen::Vector3d& w, const FactoredInertia& I,
                   const Eigen::Matrix3d& Idot, const Eigen::Vector3d& tau) {
  return {quat_rate(q, w), angular_acceleration(I, Idot, w, tau)};
}

}  // namespace

void rk4_step(RigidBodyState& s, const Eigen::Vector3d& torque, const InertiaSamples& in, double h) noexcept {
  rk4_step(s, torque, FactoredInertia(in.start), FactoredInertia(in.mid), FactoredInertia(in.end), in.rate, h);
}

void rk4_step(RigidBodyState& s, const Eigen::Vector3d& torque, const FactoredInertia& start,
              const FactoredInertia& mid, const FactoredInertia& end, const Eigen::Matrix3d& rate, double h) noexcept {
  const Eigen::Vector4d q0 = qcoeffs(s.q);
  const Eigen::Vector3d w0 = s.omega;
  const Deriv k1 = deriv(q0, w0, start, rate, torque);
  const Deriv k2 = deriv(q0 + 0.5 * h * k1.qdot, w0 + 0.5 * h * k1.wdot, mid, rate, torque);
  const Deriv k3 = deriv(q0 + 0.5 * h * k2.qdot, w0 + 0.5 * h * k2.wdot, mid, rate, torque);
  const Deriv k4 = deriv(q0 + h * k3.qdot, w0 + h * k3.wdot, end, rate, torque);
  Eigen::Vector4d q1 = q0 + (h / 6.0) * (k1.qdot + 2.0 * k2.qdot + 2.0 * k3.qdot + k4.qdot);
  s.omega = w0 + (h / 6.0) * (k1.wdot + 2.0 * k2.wdot + 2.0 * k3.wdot + k4.wdot);
  q1.normalize();
  s.q = Eigen::Quaterniond(q1[0], q1[1], q1[2], q1[3]);
}

Eigen::Vector3d euler_321(const Eigen::Quaterniond& q) noexcept {
  const Eigen::Matrix3d R = q.normalized().toRotationMatrix();
  const double s = std::clamp(-R(2, 0), -1.0, 1.0);
  const double theta = std::asin(s);
  const double phi = std::atan2(R(2, 1), R(2, 2));
  const double psi = std::atan2(R(1, 0), R(0, 0));
  return {phi, theta, psi};
}

Eigen::Quaterniond quaternion_from_euler_321(const Eigen::Vector3d& e) noexcept {
  return Eigen::Quaterniond(Eigen::AngleAxisd(e[2], Eigen::Vector3d::UnitZ()) *
                            Eigen::AngleAxisd(e[1], Eigen::Vector3d::UnitY()) *
                            Eigen::AngleAxisd(e[0], Eigen::Vector3d::UnitX()));
}

Eigen::Matrix3d euler_rate_matrix(const Eigen::Vector3d& e) noexcept {
  // Eq. (24)
  const double sp = std::sin(e[0]), cp = std::cos(e[0]);
  const double tt = std::tan(e[1]), ct = std::cos(e[1]);
  Eigen::Matrix3d S;
  S << 1.0, tt * sp, tt * cp,
       0.0, cp, -sp,
       0.0, sp / ct, cp / ct;
  return S;
}

Eigen::Vector3d error_angles(const Eigen::Quaterniond& q, const Eigen::Quaterniond& q_cmd) noexcept {
  Eigen::Quaterniond e = q_cmd.conjugate() * q;
  if (e.w() < 0) e.coeffs() = -e.coeffs();  // shortest rotation
  return euler_321(e);  // atan2/asin already return angles in (-pi, pi]
}

}  // namespace thetad::verify
