// The 6-DOF truth model (docs/design.md §16): the rotational truth's rigid body (§6: attitude
// and body rates by RK4 with the dispersed time-varying inertia and I-dot omega) coupled to the
// translation of translation.hpp (position, velocity and mass over the rotating Earth). What
// the rotational truth reads from the trajectory table -- qbar, Mach, velocity, altitude,
// thrust, and alpha/beta relative to the nominal path -- comes here from the integrated state:
// alpha, beta from the air-relative velocity in body axes, qbar and Mach from US76 at the
// integrated altitude, thrust from the back pressure there. The mass-property tables (inertia,
// thrust-line offset) are keyed by the burn progress tau = propellant used / full-throttle mass
// flow. Cutoff at the target inertial speed or at propellant depletion. The run's draws of
// mass, thrust, Isp, aerodynamic force coefficients and density act here (dispersed(); the
// rotational truth ignores them: its trajectory is the table's); the allocator is told the
// undispersed thrust (full_thrust()), as it is told the nominal effectiveness. The aerodynamic
// moments are those of the integrated aerodynamic force (its Mach-dependent coefficients, the
// run's coefficient and density draws) acting at fixed centres of pressure (AeroMomentArms,
// vehicle_6dof.hpp), where the rotational truth multiplies qbar by constant derivatives.
//
// Multi-rate coupling (docs/design.md §16, "Multi-rate coupling"). The rigid body takes one RK4
// step of length h (5 ms at 200 Hz) per step() with the torques evaluated at the step's start and
// held, as the effector torque is (zero-order hold). The translation, whose time scales are
// seconds, takes one RK4 step of length H = N h (N = translation_steps, default 8: two 20 ms
// control periods) with the attitude and the wind sampled at RK4's stage times t0, t0 + H/2 and t0
// + H (rk4_step_sampled) rather than held, and the engine throttles -- held per rigid-body step,
// with steps such as a power-pack-out -- replaced by their mean over the translation step, so that
// the propellant burned is exactly the rigid-body steps' sum. Between its steps the position and
// velocity at t0 + s are the second-order Taylor expansion from t0 with stage 1's rate (r0 + s v0 +
// s^2 a0 / 2, v0 + s a0) and the mass is exact (m0 less what the rigid-body steps so far burned at
// their throttles); each rigid-body step's air data, thrust and mass flow are evaluated there at its
// own attitude and throttle (air_at); a throttle change after the step's first rigid-body step
// is added to the expansion's thrust (finish_step). N = 1 is the single-rate coupling: one translation RK4 step
// per rigid-body step, its inputs held. Each rigid-body step's throttles are limited to the
// propellant left (limit_to_propellant, docs/design.md §16 "Depletion"): the step in which it runs
// out burns exactly the rest, and the flight ends (cutoff()).
#pragma once

#include <cstdint>

#include "thetad/verify/flight_environment.hpp"
#include "thetad/verify/sixdof_truth.hpp"
#include "thetad/verify/truth_model.hpp"
#include "thetad/verify/vehicle.hpp"
#include "thetad/verify/vehicle_6dof.hpp"

namespace thetad::verify {

/// The 6-DOF vehicle as one run's draw disperses it (docs/design.md §16):
///  - mass_scale: the lift-off mass (dry + propellant) times s_m with the propellant load
///    unchanged (the tanks are filled to the same load), so the dry mass absorbs the change:
///    m_dry' = s_m m_0 - m_prop (s_m = 1.01 is +1.29 t, +3.9 % dry);
///  - thrust_scale: every quadrant's vacuum thrust T_vac times s_T, the nozzle exit area
///    unchanged (T = k (s_T T_vac - p A_e)); at equal Isp the mass flow scales with it;
///  - isp_scale: the vacuum Isp times s_I: mass flow k s_T T_vac / (s_I Isp_vac g0);
///  - aero_force_scale: C_A, C_N, C_Y multipliers (ForceModel::aero_scale);
///  - density_scale: US76 density times it (pressure, temperature, speed of sound unchanged).
/// Throws std::invalid_argument if the dispersed dry mass is not positive.
[[nodiscard]] SixDofVehicle dispersed(const SixDofVehicle& v, const DispersionDraw& draw);

class SixDofFlightTruth final : public TruthModel {
 public:
  /// References must outlive the model.
  /// `translation_steps`: N >= 1, rigid-body steps per translation step; N > 1 must be even
  /// (stages 2 and 3 sample the inputs at a rigid-body step's start). Throws
  /// std::invalid_argument otherwise.
  SixDofFlightTruth(const Vehicle& vehicle, const SixDofVehicle& six_dof, const DispersionDraw& draw,
                    const WindField& wind, const RigidBodyState& initial,
                    int translation_steps = kDefaultTranslationSteps);
  static constexpr int kDefaultTranslationSteps = 8;

  [[nodiscard]] double time() const noexcept override { return t_; }
  [[nodiscard]] const RigidBodyState& body() const noexcept override { return body_; }
  [[nodiscard]] AirData air_data() const noexcept override;
  [[nodiscard]] double full_thrust() const noexcept override;
  [[nodiscard]] Eigen::Matrix3d believed_inertia() const noexcept override;
  [[nodiscard]] bool cutoff() const noexcept override;
  void set_commanded_attitude(const Eigen::Quaterniond&) noexcept override {}
  [[nodiscard]] Eigen::Vector3d step(double h, double throttle, const EffectorVector& position) noexcept override;

  /// The translation at its last step's end (= now at every N-th step). Its own cutoff() and
  /// propellant_depleted() are the guidance-only flight's (SixDofTruth::step is not called
  /// here): this truth's cutoff() is the flight's.
  [[nodiscard]] const SixDofTruth& translation() const noexcept { return tr_; }
  /// The translational state now: the translation's own between its steps' ends, else the
  /// Taylor expansion from the last one.
  [[nodiscard]] const TranslationState& translation_now() const noexcept { return now_; }

 private:
  /// Air data and forces at the current state (attitude, wind at the current altitude),
  /// evaluated at the first call after a step and kept until the next.
  [[nodiscard]] const AirState& air_state() const noexcept;
  /// The wind at the current time and altitude, evaluated at the first call after a step.
  [[nodiscard]] const Eigen::Vector3d& wind_now() const noexcept;

  /// The translation's inputs at the current state: attitude, per-quadrant throttles (the
  /// schedule's times the engine effector positions), wind at the current altitude.
  [[nodiscard]] TranslationInputs inputs(double throttle, const EffectorVector& position) const noexcept;
  /// The translation's part of step() before the rigid body's: the air data, thrust and mass
  /// flow at the step's start (what holds the torques); stage 1 or the stage inputs recorded.
  [[nodiscard]] AirState advance_translation(const TranslationInputs& in, double h) noexcept;
  /// After the rigid body's step: the translation step completed every N-th step (stage 4's
  /// inputs at the new attitude), else the state now from the Taylor expansion.
  void finish_step(const TranslationInputs& in, double h) noexcept;
  /// The throttles summed over the quadrants and the translation step's rigid-body steps so far.
  [[nodiscard]] double burned_throttle() const noexcept;

  const Vehicle& v_;
  const DispersionDraw& draw_;
  const WindField& wind_;
  SixDofTruth tr_;
  int n_tr_ = kDefaultTranslationSteps;  ///< N
  int phase_ = 0;                        ///< rigid-body steps since the translation's last step
  TranslationState now_;                 ///< the translational state at t_
  TranslationRate k1_{};                 ///< stage 1 of the translation step under way
  std::array<TranslationInputs, 3> stage_in_{};  ///< its inputs at t0, t0 + H/2, t0 + H
  std::array<double, 4> throttle_sum_{};         ///< per quadrant, summed over its rigid-body steps
  double k1_throttle_ = 0.0;                     ///< throttle sum stage 1 was evaluated with ...
  double thrust_per_throttle_ = 0.0;             ///< ... its thrust and mass flow per unit of it
  double mass_flow_per_throttle_ = 0.0;
  double dk_sum_ = 0.0;   ///< sum over the steps so far of (throttle sum - stage 1's) ...
  double dk_moment_ = 0.0;  ///< ... and of (j + 1/2) times it, j = the step's index
  bool depleted_ = false;  ///< a step burned the last of the propellant (cutoff)
  RigidBodyState body_;
  double t_ = 0.0, mdot_full_ = 1.0;
  std::int64_t steps_ = 0;  ///< steps taken: t_ = steps_ h
  double nominal_thrust_vac_n_ = 0.0;  ///< per quadrant, undispersed: what the flight computer knows
  Table::Point at_tau_{};
  FactoredInertia I_start_;
  AeroMomentArms arms_;     ///< where the aerodynamic forces act
  Table::Point mach_at_{};  ///< the force table's segment at the last step's Mach
  Eigen::Matrix3d C_IB_;    ///< body to ECI at body_.q (updated with it)
  mutable AirState air_;    ///< air_state() (zero throttles: no thrust, no mass flow)
  mutable AirData air_data_;  ///< air_data() from it
  mutable bool air_valid_ = false;
  mutable Eigen::Vector3d wind_now_ = Eigen::Vector3d::Zero();  ///< wind at t_ and now_'s altitude
  mutable bool wind_valid_ = false;
};

}  // namespace thetad::verify
