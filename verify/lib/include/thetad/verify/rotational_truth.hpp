// The rotational truth model (docs/design.md §6): attitude and body rates integrated by
// RK4 with the dispersed, time-varying inertia and its I-dot*omega term (truth_model.hpp);
// the translation is not integrated but read from the vehicle's trajectory table, keyed by
// the burn progress tau (d tau / dt = throttle), which ends at cutoff (Vehicle::tau_meco_s).
// The nominal path is flown at zero incidence along the commanded body x axis, so α and β
// come from the attitude error and the wind.
//
// Torques: the effectors' (true, dispersed effectiveness at the table's q̄ and thrust), the
// thrust line's offset from the (dispersed) centre of gravity, and the incidence moments
// q̄·(roll/β, pitch/α, yaw/β derivatives of the vehicle file).
#pragma once

#include <cstdint>

#include "thetad/verify/flight_environment.hpp"
#include "thetad/verify/truth_model.hpp"
#include "thetad/verify/vehicle.hpp"

namespace thetad::verify {

class RotationalTruth final : public TruthModel {
 public:
  /// `initial` at t = 0; `draw` and `wind` must outlive the model.
  RotationalTruth(const Vehicle& vehicle, const DispersionDraw& draw, const WindField& wind,
                  const RigidBodyState& initial);

  [[nodiscard]] double time() const noexcept override { return t_; }
  [[nodiscard]] const RigidBodyState& body() const noexcept override { return body_; }
  [[nodiscard]] AirData air_data() const noexcept override;
  [[nodiscard]] double full_thrust() const noexcept override;
  [[nodiscard]] Eigen::Matrix3d believed_inertia() const noexcept override;
  [[nodiscard]] bool cutoff() const noexcept override;
  void set_commanded_attitude(const Eigen::Quaterniond& q_cmd) noexcept override;
  [[nodiscard]] Eigen::Vector3d step(double h, double throttle, const EffectorVector& position) noexcept override;

  /// Burn progress tau, s of full-throttle burn.
  [[nodiscard]] double progress() const noexcept { return tau_; }

 private:
  /// (alpha, beta) of the air-relative velocity at speed V, altitude alt and time t (rad).
  [[nodiscard]] Eigen::Vector2d incidence(double V, double alt, double t) const noexcept;

  const Vehicle& v_;
  const DispersionDraw& draw_;
  const WindField& wind_;
  RigidBodyState body_;
  double t_ = 0.0, tau_ = 0.0;
  std::int64_t steps_ = 0;  ///< steps taken: t_ = steps_ h
  // The trajectory table located at tau (once per step, at its end: the start of the next).
  Table::Point at_tau_{};
  Eigen::Vector3d cmd_x_axis_ = Eigen::Vector3d::UnitX();  // commanded body x axis, launch frame
  // Truth inertia (dispersed) at tau, factored: the end of one RK4 step is the start of the next.
  FactoredInertia I_start_;
  // air_data() of the current state and command, evaluated once: the flight computer and the
  // recorders read it several times a cycle; step() and set_commanded_attitude() invalidate it.
  mutable AirData air_{};
  mutable bool air_valid_ = false;
};

}  // namespace thetad::verify
