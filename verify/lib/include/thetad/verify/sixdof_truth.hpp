// The translational half of the 6-DOF truth as one component (docs/design.md §16): the
// vehicle's position, velocity and mass over the rotating Earth, advanced one step at a time
// with the attitude (from the rotational truth, §6) and the engine throttles held over the
// step; air data (alpha, beta, qbar, Mach, airspeed) and the burn progress tau come from the
// integrated state. Cutoff at the target inertial speed or at propellant depletion.
//
// guidance_only_flight() flies it alone with the attitude equal to the command (perfect
// tracking): the trajectory the open-loop guidance gives, for comparison with the
// rotational truth's table (the test and the plot of docs/design.md §16).
#pragma once

#include "thetad/verify/translation.hpp"
#include "thetad/verify/vehicle.hpp"
#include "thetad/verify/vehicle_6dof.hpp"

#include <Eigen/Geometry>

#include <array>
#include <vector>

namespace thetad::verify {

class SixDofTruth {
 public:
  /// `full_throttle_mass_flow`: the rotational table's d(mass)/d(tau) (kg/s), which turns
  /// propellant used into the burn progress tau that keys the vehicle's mass-property tables.
  SixDofTruth(const SixDofVehicle& v, double full_throttle_mass_flow);
  /// On the pad at rest with the Earth, mass = gross mass; t = 0.
  void reset();
  /// One RK4 step of length h from time t: attitude q (body to launch frame), per-quadrant
  /// throttles, wind in the local downrange frame, all held. Air data afterwards are those
  /// at the step's start (what held the forces); call update_air() for the new state.
  void step(const Eigen::Quaterniond& q_body_launch, const std::array<double, 4>& throttle,
            const Eigen::Vector3d& wind, double t, double h) noexcept;
  /// The same with the inputs given (attitude as C_IB, throttles, thrust dispersion, wind).
  /// Both limit the throttles to the propellant left (limit_to_propellant): the step in which
  /// it runs out burns exactly the rest and sets propellant_depleted().
  void step(TranslationInputs in, double t, double h) noexcept;
  /// Air data at the current state and time with attitude q (no integration).
  void update_air(const Eigen::Quaterniond& q_body_launch, const Eigen::Vector3d& wind, double t) noexcept;

  [[nodiscard]] const TranslationState& state() const noexcept { return s_; }
  [[nodiscard]] TranslationState& state() noexcept { return s_; }
  [[nodiscard]] const AirState& air() const noexcept { return air_; }
  [[nodiscard]] ForceModel& forces() noexcept { return f_; }
  [[nodiscard]] const ForceModel& forces() const noexcept { return f_; }
  /// Burn progress: propellant used / full-throttle mass flow (s).
  [[nodiscard]] double tau() const noexcept { return (gross_ - s_.mass) / mdot_full_; }
  [[nodiscard]] double inertial_speed() const noexcept { return s_.v.norm(); }
  [[nodiscard]] double relative_speed() const noexcept { return earth_relative_velocity(s_, f_.earth).norm(); }
  [[nodiscard]] bool propellant_depleted() const noexcept { return depleted_ || s_.mass <= f_.dry_mass_kg; }
  [[nodiscard]] bool cutoff() const noexcept { return inertial_speed() >= v_cutoff_ || propellant_depleted(); }
  /// Body-to-ECI rotation for attitude q (body to launch frame).
  [[nodiscard]] Eigen::Matrix3d body_to_eci(const Eigen::Quaterniond& q) const noexcept {
    return C_IL_ * q.toRotationMatrix();
  }
  [[nodiscard]] const Eigen::Matrix3d& launch_to_eci_matrix() const noexcept { return C_IL_; }
  [[nodiscard]] double gross_mass() const noexcept { return gross_; }
  [[nodiscard]] double cutoff_speed() const noexcept { return v_cutoff_; }

 private:
  ForceModel f_;
  LaunchSite site_;
  Eigen::Matrix3d C_IL_;
  double gross_ = 0, mdot_full_ = 1, v_cutoff_ = 0;
  TranslationState s_;
  AirState air_;
  bool depleted_ = false;  ///< a step burned the last of the propellant
};

/// One sample of guidance_only_flight().
struct FlightSample {
  double t = 0, tau = 0, altitude_m = 0, relative_speed_m_s = 0, inertial_speed_m_s = 0, mach = 0, qbar_pa = 0;
  double alpha_deg = 0, beta_deg = 0, mass_kg = 0, downrange_m = 0, flight_path_deg = 0;
};

struct GuidanceOnlyOptions {
  double dt = 0.005;            ///< integration step
  double sample_every_s = 0.5;  ///< output spacing
  double ppo_time_s = -1;       ///< power-pack-out from this time (< 0: none) ...
  double ppo_fraction = 0.5;    ///< ... at this thrust fraction
  bool thrust_reduction = true;
  double mass_scale = 1;        ///< dispersions: gross mass (propellant unchanged) ...
  double thrust_scale = 1;      ///< ... and thrust at equal mass flow
  double max_time_s = 400;
  double stop_at_tau = -1;      ///< >= 0: fly to this burn progress instead of the cutoff speed
};

struct GuidanceOnlyResult {
  std::vector<FlightSample> samples;
  double cutoff_time_s = 0;
  bool depleted = false;  ///< cut off by propellant depletion (else by the target speed)
  FlightSample at_cutoff;
};

/// The 6-DOF translation flown with attitude = the guidance command (vs relative speed) and
/// the rotational truth's throttle schedule (thrust reduction, PPO). Allocates its samples.
[[nodiscard]] GuidanceOnlyResult guidance_only_flight(const Vehicle& veh, const SixDofVehicle& sd,
                                                      const GuidanceOnlyOptions& opt = {});

/// Mach of the nominal guidance-only flight (guidance_only_flight() with the default options,
/// sampled every step) at each time of `t` (s): linear between the samples and from Mach 0 at
/// lift-off, the last sample's after cutoff. The PID baseline's design evaluates the 6-DOF
/// truth's Mach-dependent moments there (data/pid/README.md). Allocates.
[[nodiscard]] std::vector<double> nominal_mach_at(const Vehicle& veh, const SixDofVehicle& sd, const std::vector<double>& t);

}  // namespace thetad::verify
