// The rotational truth model (rotational_truth.hpp).
#include "thetad/verify/rotational_truth.hpp"

#include <cmath>

namespace thetad::verify {

RotationalTruth::RotationalTruth(const Vehicle& vehicle, const DispersionDraw& draw, const WindField& wind,
                                 const RigidBodyState& initial)
    : v_(vehicle), draw_(draw), wind_(wind), body_(initial), at_tau_(vehicle.trajectory.locate(0.0)),
      I_start_(vehicle.inertia(at_tau_, draw.inertia_scale)) {}

AirData RotationalTruth::air_data() const noexcept {
  if (air_valid_) return air_;  // a pure function of (tau, t, q, command): see the header
  const Table& tb = v_.trajectory;
  AirData& a = air_;
  a = AirData{};
  a.velocity = tb.at(kVelocity, at_tau_);
  a.qbar = tb.at(kQbar, at_tau_);
  a.mach = tb.at(kMach, at_tau_);
  a.altitude = tb.at(kAltitude, at_tau_);
  if (a.qbar > 0.0 && a.velocity > 1.0) {
    const Eigen::Vector2d ab = incidence(a.velocity, a.altitude, t_);
    a.alpha = ab[0];
    a.beta = ab[1];
  }
  air_valid_ = true;
  return a;
}

double RotationalTruth::full_thrust() const noexcept { return v_.trajectory.at(kThrustFull, at_tau_); }

Eigen::Matrix3d RotationalTruth::believed_inertia() const noexcept { return v_.inertia(at_tau_); }

bool RotationalTruth::cutoff() const noexcept { return tau_ >= v_.tau_meco_s; }

void RotationalTruth::set_commanded_attitude(const Eigen::Quaterniond& q_cmd) noexcept {
  cmd_x_axis_ = q_cmd * Eigen::Vector3d::UnitX();
  air_valid_ = false;
}

Eigen::Vector2d RotationalTruth::incidence(double V, double alt, double t) const noexcept {
  const Eigen::Vector3d v_air = V * cmd_x_axis_ - wind_.at(t, alt);
  const Eigen::Vector3d vb = body_.q.conjugate() * v_air;
  return {std::atan2(vb.z(), vb.x()), std::atan2(vb.y(), std::hypot(vb.x(), vb.z()))};
}

Eigen::Vector3d RotationalTruth::step(double h, double throttle, const EffectorVector& position) noexcept {
  const Table& tb = v_.trajectory;
  const Eigen::Vector4d& is = draw_.inertia_scale;
  const double dtau = throttle * h;
  const double tau_mid = tau_ + 0.5 * dtau, tau1 = tau_ + dtau;
  const Table::Point at_mid = tb.locate(tau_mid, at_tau_);
  const Table::Point at_end = tb.locate(tau1, at_mid);
  const FactoredInertia I_mid(v_.inertia(at_mid, is));
  const FactoredInertia I_end(v_.inertia(at_end, is));
  const Eigen::Matrix3d I_rate = v_.inertia_rate(at_mid, is, throttle);

  const double qbar = tb.at(kQbar, at_mid);
  const double thrust = throttle * tb.at(kThrustFull, at_mid);
  const EffectivenessMatrix B_true = effectiveness(v_, qbar, 0.25 * thrust, draw_.effectiveness_scale);
  const Eigen::Vector3d achieved = B_true * position;

  // thrust-line offset from the CG: nominal vertical offset + dispersed CG offset
  Eigen::Vector3d tau_dist(0.0, thrust * (tb.at(kThrustZOffset, at_mid) + draw_.cg_z), -thrust * draw_.cg_y);
  // aerodynamic incidence from attitude error and wind (nominal trajectory flown at zero incidence)
  const double V = tb.at(kVelocity, at_mid);
  if (qbar > 0.0 && V > 1.0) {
    const Eigen::Vector2d ab = incidence(V, tb.at(kAltitude, at_mid), t_);
    const double alpha = ab[0], beta = ab[1];
    tau_dist += qbar * Eigen::Vector3d(v_.roll_per_beta_m3 * beta, v_.pitch_per_alpha_m3 * alpha, v_.yaw_per_beta_m3 * beta);
  }
  rk4_step(body_, achieved + tau_dist, I_start_, I_mid, I_end, I_rate, h);
  I_start_ = I_end;
  at_tau_ = at_end;
  tau_ = tau1;
  t_ = static_cast<double>(++steps_) * h;  // k h, not a running sum (truth_model.hpp)
  air_valid_ = false;
  return achieved;
}

}  // namespace thetad::verify
