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

void rk4_step(RigidBodyState& s, const Eigen::Vector3d& torque, const InertiaSamples& in, double h) noexcept {
  rk4_step(s, torque, FactoredInertia(in.start), FactoredInertia(in.mid), FactoredInertia(in.end), in.rate, h);
}

namespace {

// One RK4 stage in plain scalars: q-dot = 1/2 q (x) [0, w] and
// I w-dot = tau - w x (I w) - I-dot w (angular_acceleration above). Eigen's 3-vector
// expressions shuffled and spilled here (the step was ~15% of a campaign's time); the
// operations and their order are those the Eigen form evaluated, so the trajectories are
// bit-identical to it (checked on a 46-scenario campaign's summary and run files).
struct Stage {
  double q[4];  // (w, x, y, z) rate
  double w[3];  // omega-dot
};

inline void stage(const double q[4], const double w[3], const FactoredInertia& I, const Eigen::Matrix3d& Id,
                  const double tau[3], Stage& k) noexcept {
  const Eigen::Matrix3d& J = I.I;
  const double h0 = J(0, 0) * w[0] + J(0, 1) * w[1] + J(0, 2) * w[2];
  const double h1 = J(1, 0) * w[0] + J(1, 1) * w[1] + J(1, 2) * w[2];
  const double h2 = J(2, 0) * w[0] + J(2, 1) * w[1] + J(2, 2) * w[2];
  const double d0 = Id(0, 0) * w[0] + Id(0, 1) * w[1] + Id(0, 2) * w[2];
  const double d1 = Id(1, 0) * w[0] + Id(1, 1) * w[1] + Id(1, 2) * w[2];
  const double d2 = Id(2, 0) * w[0] + Id(2, 1) * w[1] + Id(2, 2) * w[2];
  const Eigen::Vector3d rhs((tau[0] - (w[1] * h2 - w[2] * h1)) - d0, (tau[1] - (w[2] * h0 - w[0] * h2)) - d1,
                            (tau[2] - (w[0] * h1 - w[1] * h0)) - d2);
  const Eigen::Vector3d a = I.solve(rhs);
  k.w[0] = a[0];
  k.w[1] = a[1];
  k.w[2] = a[2];
  const double qw = q[0], qx = q[1], qy = q[2], qz = q[3];
  k.q[0] = 0.5 * (-qx * w[0] - qy * w[1] - qz * w[2]);
  k.q[1] = 0.5 * (qw * w[0] + qy * w[2] - qz * w[1]);
  k.q[2] = 0.5 * (qw * w[1] + qz * w[0] - qx * w[2]);
  k.q[3] = 0.5 * (qw * w[2] + qx * w[1] - qy * w[0]);
}

}  // namespace

void rk4_step(RigidBodyState& s, const Eigen::Vector3d& torque, const FactoredInertia& start,
              const FactoredInertia& mid, const FactoredInertia& end, const Eigen::Matrix3d& rate, double h) noexcept {
  const double q0[4] = {s.q.w(), s.q.x(), s.q.y(), s.q.z()};
  const double w0[3] = {s.omega[0], s.omega[1], s.omega[2]};
  const double tau[3] = {torque[0], torque[1], torque[2]};
  const double hh = 0.5 * h;
  Stage k1, k2, k3, k4;
  double q[4], w[3];
  stage(q0, w0, start, rate, tau, k1);
  for (int i = 0; i < 4; ++i) q[i] = q0[i] + hh * k1.q[i];
  for (int i = 0; i < 3; ++i) w[i] = w0[i] + hh * k1.w[i];
  stage(q, w, mid, rate, tau, k2);
  for (int i = 0; i < 4; ++i) q[i] = q0[i] + hh * k2.q[i];
  for (int i = 0; i < 3; ++i) w[i] = w0[i] + hh * k2.w[i];
  stage(q, w, mid, rate, tau, k3);
  for (int i = 0; i < 4; ++i) q[i] = q0[i] + h * k3.q[i];
  for (int i = 0; i < 3; ++i) w[i] = w0[i] + h * k3.w[i];
  stage(q, w, end, rate, tau, k4);
  const double h6 = h / 6.0;
  Eigen::Vector4d q1;
  for (int i = 0; i < 4; ++i) q1[i] = q0[i] + h6 * (((k1.q[i] + 2.0 * k2.q[i]) + 2.0 * k3.q[i]) + k4.q[i]);
  for (int i = 0; i < 3; ++i) s.omega[i] = w0[i] + h6 * (((k1.w[i] + 2.0 * k2.w[i]) + 2.0 * k3.w[i]) + k4.w[i]);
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
