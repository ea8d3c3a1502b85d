// Translational dynamics of the 6-DOF truth over a spherical rotating Earth
// (docs/design.md §16).
//
// Frames (all right-handed):
//  - ECEF E: z along the spin axis, x through latitude 0, longitude 0.
//  - ECI I: the ECEF axes at the launch instant t = 0, fixed in inertial space; the Earth
//    turns about z at omega_E, so C_IE(t) = Rz(omega_E t). Position r, velocity v, and the
//    equations of motion are in I.
//  - Launch frame L: at the launch site at t = 0, x horizontal downrange (azimuth A from
//    north), y horizontal to the right, z down (towards the centre of the sphere), frozen in
//    inertial space. This is the rotational truth's frame (§6): the attitude quaternion maps
//    body to L, and body rates are inertial rates. C_IL is constant.
//  - Body B: x forward, y right, z down. C_IB = C_IL C_LB(q).
//  - Local downrange frame at the vehicle: as L but at the current position and time
//    (Earth-fixed directions). Winds are given in it (x = "towards downrange").
// Altitude h = |r| - R (sphere of radius R); latitude and longitude are geocentric on the
// sphere (a spherical Earth, so geodetic = geocentric).
//
// Equations (m the mass, per engine quadrant j the throttle k_j >= 0):
//   r' = v
//   v' = g(r) + C_IB (F_thrust + F_aero) / m
//   m' = -sum_j k_j T_vac / (Isp_vac g0)
// g: inverse square + J2 (zonal second harmonic). Thrust per quadrant T_j = k_j (T_vac - p A_e)
// with A_e = (T_vac - T_sl) / p0 (an engine whose thrust rises with falling back pressure p at
// constant mass flow), along body x. Aerodynamic force in body axes
//   F_aero = qbar S [-C_A(M), C_Y_beta(M) beta, -C_N_alpha(M) alpha] (each coefficient times
//   its dispersion multiplier, ForceModel::aero_scale; rho times ForceModel::density_scale),
// with the air-relative velocity v_air = v - omega_E x r - wind, its body components (u, v, w),
// alpha = atan2(w, u), beta = asin(v / |v_air|), qbar = rho |v_air|^2 / 2, M = |v_air| / a, and
// rho, a, p from US76 at h (atmosphere.hpp).
#pragma once

#include "thetad/verify/atmosphere.hpp"
#include "thetad/verify/vehicle.hpp"

#include <Eigen/Dense>
#include <Eigen/Geometry>

#include <array>

namespace thetad::verify {

inline constexpr double kStandardGravity = 9.80665;  ///< g0, m/s^2 (Isp reference)

/// The Earth: WGS 84 gravitational parameter, equatorial radius (used as the sphere's radius
/// and as the J2 reference radius), J2 and rotation rate.
struct EarthModel {
  double mu = 3.986004418e14;  ///< m^3/s^2
  double radius_m = 6378137.0;
  double j2 = 1.08262668e-3;
  double omega = 7.2921150e-5;  ///< rad/s
  /// No gravity, no rotation (for the rocket-equation check).
  static EarthModel none() { return EarthModel{0.0, 6378137.0, 0.0, 0.0}; }
};

/// Gravitational acceleration at r (ECI, m): -mu r/|r|^3 plus the J2 term.
[[nodiscard]] Eigen::Vector3d gravity(const Eigen::Vector3d& r, const EarthModel& e) noexcept;
/// Its potential U (g = -grad U): -mu/|r| (1 - J2 (R/|r|)^2 P2(z/|r|)), P2(s) = (3 s^2 - 1)/2.
[[nodiscard]] double gravity_potential(const Eigen::Vector3d& r, const EarthModel& e) noexcept;

/// Launch site and the constant launch-frame rotation.
struct LaunchSite {
  double latitude_deg = 0, longitude_deg = 0, azimuth_deg = 0, altitude_m = 0;
};
/// The local downrange frame (x azimuth A, y right, z down) at geocentric (lat, lon), as
/// columns in ECEF axes.
[[nodiscard]] Eigen::Matrix3d downrange_frame_ecef(double lat_rad, double lon_rad, double azimuth_rad) noexcept;
/// C_IL (launch frame to ECI) and the launch position in ECI.
[[nodiscard]] Eigen::Matrix3d launch_to_eci(const LaunchSite& s) noexcept;
[[nodiscard]] Eigen::Vector3d launch_position_eci(const LaunchSite& s, const EarthModel& e) noexcept;

/// Engines and aerodynamics of the 6-DOF truth (all four quadrants alike).
struct ForceModel {
  EarthModel earth;
  double thrust_vac_n = 0;     ///< per quadrant at throttle 1
  double exit_area_m2 = 0;     ///< per quadrant, A_e = (T_vac - T_sl) / p0
  double isp_vac_s = 1;        ///< vacuum specific impulse
  double dry_mass_kg = 0;      ///< the mass with the propellant gone (limit_to_propellant)
  double reference_area_m2 = 0;
  Table aero;                  ///< vs Mach: columns kCA, kCNalpha, kCYbeta (per rad)
  bool atmosphere = true;      ///< false: vacuum (no pressure, no aerodynamic force)
  double density_scale = 1;    ///< dispersion of US76 density (pressure unchanged)
  Eigen::Vector3d aero_scale = Eigen::Vector3d::Ones();  ///< dispersion of C_A, C_N, C_Y (multipliers)
  double wind_azimuth_rad = 0; ///< x axis of the local frame the wind is given in (the launch azimuth)
};
enum AeroColumn : int { kCA = 0, kCNalpha, kCYbeta, kNumAeroColumns };

struct TranslationState {
  Eigen::Vector3d r = Eigen::Vector3d::Zero();  ///< ECI, m
  Eigen::Vector3d v = Eigen::Vector3d::Zero();  ///< ECI, m/s
  double mass = 0;                              ///< kg
};

/// What the translation holds constant over one step (zero-order hold, like the torque).
struct TranslationInputs {
  Eigen::Matrix3d C_IB = Eigen::Matrix3d::Identity();  ///< body to ECI
  std::array<double, 4> throttle{0, 0, 0, 0};           ///< per quadrant, >= 0
  double thrust_scale = 1;                              ///< dispersion of thrust at equal mass flow (Isp)
  Eigen::Vector3d wind = Eigen::Vector3d::Zero();       ///< local downrange frame, m/s ("towards")
};

/// Air data and forces at one state (outputs of the derivative, for moments and metrics).
struct AirState {
  double altitude_m = 0;
  double qbar_pa = 0, mach = 0, alpha_rad = 0, beta_rad = 0, airspeed_m_s = 0;
  double pressure_pa = 0, thrust_n = 0, mass_flow_kg_s = 0;
  Eigen::Vector3d v_air_body = Eigen::Vector3d::Zero();
};

struct TranslationRate {
  Eigen::Vector3d r_dot, v_dot;
  double m_dot;
};

/// The right-hand side at (state, t); fills `air` if non-null. noexcept, allocation-free.
/// Nothing depends on t explicitly: the Earth-fixed local frame the wind is given in is
/// formed from r and the spin axis alone (translation.cpp), so the Earth's rotation angle
/// omega t is never evaluated.
[[nodiscard]] TranslationRate translation_rate(const ForceModel& f, const TranslationState& s, double t,
                                               const TranslationInputs& in, AirState* air = nullptr) noexcept;
/// The aerodynamic force in body axes at air data `a`: qbar S [-C_A, C_Y_beta beta, -C_N_alpha
/// alpha] with the coefficients at a.mach (times their dispersion multipliers), without
/// the thrust. `mach_at`: the Mach table's segment, in: a hint, out: this Mach's. noexcept.
[[nodiscard]] Eigen::Vector3d aero_force_body(const ForceModel& f, const AirState& a, Table::Point& mach_at) noexcept;
/// One classical RK4 step of length h, inputs held; `air` (if non-null) = air data at the
/// step's start. The mass flow follows the throttles (set_thrust): keep them within the
/// propellant left with limit_to_propellant() first.
void rk4_step(TranslationState& s, const ForceModel& f, const TranslationInputs& in, double t, double h,
              AirState* air = nullptr) noexcept;

/// The air data, thrust and mass flow at (state, inputs) alone, without the derivative: the
/// same values translation_rate() writes to `air`. noexcept, allocation-free.
[[nodiscard]] AirState air_at(const ForceModel& f, const TranslationState& s, const TranslationInputs& in) noexcept;
/// Sets a.thrust_n and a.mass_flow_kg_s at (state, inputs) from a.pressure_pa, as air_at()
/// does: the part of the air data that depends on the throttles. The throttles alone decide
/// (the mass is not tested: an RK4 stage's predicted state at a step's end may sit a rounding
/// below the dry mass when the step burns exactly the rest). noexcept.
void set_thrust(const ForceModel& f, const TranslationState& s, const TranslationInputs& in, AirState& a) noexcept;
/// The propellant limit of one step of length h (docs/design.md §16, "Depletion"): scales the
/// throttles by phi = min(1, (mass - m_dry) / (h mdot)), mdot the mass flow at them, so that
/// the step burns at most the propellant left (phi = 0 at or below the dry mass). Engines that
/// burn out inside the step are flown at phi times their throttle over the whole step: the
/// propellant used is exactly the rest and the impulse that of the remaining burn; only its
/// placement within the step (second order in h on the position) is not resolved. Returns phi.
double limit_to_propellant(const ForceModel& f, double mass, double h, std::array<double, 4>& throttle) noexcept;
/// translation_rate(f, s, t, in) from the air data `air` = air_at(f, s, in) already evaluated
/// (the same value, without evaluating the air data again). noexcept, allocation-free.
[[nodiscard]] TranslationRate translation_rate(const ForceModel& f, const TranslationState& s,
                                               const TranslationInputs& in, const AirState& air) noexcept;
/// One classical RK4 step of length h with the inputs sampled at the stage times instead of
/// held: stage 1's rate k1 (at t, with the inputs of t) is given, in[1] holds the inputs at
/// t + h/2 (stages 2 and 3), in[2] those at t + h (stage 4); in[0] is not read. With inputs
/// that vary smoothly this keeps RK4's order where rk4_step()'s hold is first order in h
/// (docs/design.md §16: the 6-DOF truth's multi-rate coupling).
void rk4_step_sampled(TranslationState& s, const ForceModel& f, const TranslationRate& k1,
                      const std::array<TranslationInputs, 3>& in, double h) noexcept;

/// Earth-relative velocity v - omega_E x r (ECI axes).
[[nodiscard]] Eigen::Vector3d earth_relative_velocity(const TranslationState& s, const EarthModel& e) noexcept;

}  // namespace thetad::verify
