// Translational dynamics over a spherical rotating Earth (translation.hpp; docs/design.md §16).
#include "thetad/verify/translation.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace thetad::verify {

namespace {
constexpr double kDeg = std::numbers::pi / 180.0;
constexpr double kP0 = 101325.0;
}  // namespace

Eigen::Vector3d gravity(const Eigen::Vector3d& r, const EarthModel& e) noexcept {
  // g = -grad U with U of gravity_potential: the point mass plus
  //   -(3/2) J2 mu R^2 / r^5 [x (1 - 5 z^2/r^2), y (1 - 5 z^2/r^2), z (3 - 5 z^2/r^2)].
  const double r2 = r.squaredNorm();
  const double rn = std::sqrt(r2);
  const double mu_r3 = e.mu / (r2 * rn);
  const double k = 1.5 * e.j2 * e.radius_m * e.radius_m / r2;
  const double s2 = r.z() * r.z() / r2;
  return -mu_r3 * Eigen::Vector3d(r.x() * (1.0 + k * (1.0 - 5.0 * s2)), r.y() * (1.0 + k * (1.0 - 5.0 * s2)),
                                  r.z() * (1.0 + k * (3.0 - 5.0 * s2)));
}

double gravity_potential(const Eigen::Vector3d& r, const EarthModel& e) noexcept {
  const double rn = r.norm();
  const double s = r.z() / rn;
  const double q = e.radius_m / rn;
  return -e.mu / rn * (1.0 - e.j2 * q * q * 0.5 * (3.0 * s * s - 1.0));
}

Eigen::Matrix3d downrange_frame_ecef(double lat, double lon, double az) noexcept {
  const double sp = std::sin(lat), cp = std::cos(lat), sl = std::sin(lon), cl = std::cos(lon);
  const Eigen::Vector3d north(-sp * cl, -sp * sl, cp), east(-sl, cl, 0.0), down(-cp * cl, -cp * sl, -sp);
  Eigen::Matrix3d C;
  C.col(0) = std::cos(az) * north + std::sin(az) * east;
  C.col(1) = -std::sin(az) * north + std::cos(az) * east;
  C.col(2) = down;
  return C;
}

Eigen::Matrix3d launch_to_eci(const LaunchSite& s) noexcept {
  // ECI = ECEF at t = 0
  return downrange_frame_ecef(s.latitude_deg * kDeg, s.longitude_deg * kDeg, s.azimuth_deg * kDeg);
}

Eigen::Vector3d launch_position_eci(const LaunchSite& s, const EarthModel& e) noexcept {
  return -(e.radius_m + s.altitude_m) * launch_to_eci(s).col(2);
}

Eigen::Vector3d earth_relative_velocity(const TranslationState& s, const EarthModel& e) noexcept {
  return s.v - Eigen::Vector3d(0.0, 0.0, e.omega).cross(s.r);
}

void set_thrust(const ForceModel& f, const TranslationState& /*s*/, const TranslationInputs& in, AirState& a) noexcept {
  double k_sum = 0.0;
  for (double k : in.throttle) k_sum += k;
  a.thrust_n = in.thrust_scale * k_sum * (f.thrust_vac_n - a.pressure_pa * f.exit_area_m2);
  a.mass_flow_kg_s = k_sum * f.thrust_vac_n / (f.isp_vac_s * kStandardGravity);
}

double limit_to_propellant(const ForceModel& f, double mass, double h, std::array<double, 4>& throttle) noexcept {
  const double left = mass - f.dry_mass_kg;
  double k_sum = 0.0;
  for (double k : throttle) k_sum += k;
  const double burn = h * k_sum * f.thrust_vac_n / (f.isp_vac_s * kStandardGravity);  // set_thrust's mass flow
  double phi = 1.0;
  if (!(left > 0.0)) {
    phi = 0.0;
  } else if (burn > left) {
    phi = left / burn;
  } else {
    return 1.0;
  }
  for (double& k : throttle) k *= phi;
  return phi;
}

namespace {

/// The wind (local downrange frame: x along azimuth A, y right, z down) as north, east, down
/// components: one horizontal rotation, held over a step.
Eigen::Vector3d wind_ned(const ForceModel& f, const Eigen::Vector3d& w) noexcept {
  // cos and sin of the azimuth kept per thread: a flight asks for the same one every step
  struct Rotation {
    double azimuth = 0.0, c = 1.0, s = 0.0;
  };
  thread_local Rotation rot;
  if (f.wind_azimuth_rad != rot.azimuth) rot = {f.wind_azimuth_rad, std::cos(f.wind_azimuth_rad), std::sin(f.wind_azimuth_rad)};
  return {rot.c * w.x() - rot.s * w.y(), rot.s * w.x() + rot.c * w.y(), w.z()};
}

/// The air data, thrust and mass flow at one state (the first half of rate_ned()).
/// The local north, east, down directions at r are Earth-fixed directions, but they depend
/// only on r and the spin axis (z of both ECI and ECEF), so they are formed in ECI from r
/// directly -- the same vectors downrange_frame_ecef() gives at the vehicle's latitude and
/// longitude, rotated by C_IE = Rz(omega t), without the trigonometry:
///   down = -r/|r|, east = z x r / |z x r|, north = east x down... written out as
///   north = (-z x, -z y, rho^2) / (|r| rho), rho = |(x, y)|.
AirState air_ned(const ForceModel& f, const TranslationState& s, const TranslationInputs& in,
                 const Eigen::Vector3d& w_ned, bool has_wind) noexcept {
  AirState a;
  const double rn = s.r.norm();
  a.altitude_m = rn - f.earth.radius_m;
  AtmosphereState atm;
  if (f.atmosphere) {
    atm = us76(a.altitude_m);
    a.pressure_pa = atm.pressure_pa;
  }
  set_thrust(f, s, in, a);
  if (f.atmosphere) {
    Eigen::Vector3d v_air = earth_relative_velocity(s, f.earth);
    if (has_wind) {
      const double x = s.r.x(), y = s.r.y(), z = s.r.z();
      const double rho = std::sqrt(x * x + y * y);
      const double k = 1.0 / (rn * rho);
      const Eigen::Vector3d north(-z * x * k, -z * y * k, rho * rho * k), east(-y / rho, x / rho, 0.0);
      v_air -= w_ned.x() * north + w_ned.y() * east - (w_ned.z() / rn) * s.r;
    }
    a.v_air_body = in.C_IB.transpose() * v_air;
    a.airspeed_m_s = a.v_air_body.norm();
    const double density = atm.density_kg_m3 * f.density_scale;
    a.qbar_pa = 0.5 * density * a.airspeed_m_s * a.airspeed_m_s;
    a.mach = a.airspeed_m_s / atm.speed_of_sound_m_s;
    if (a.airspeed_m_s > 0.0) {
      a.alpha_rad = std::atan2(a.v_air_body.z(), a.v_air_body.x());
      a.beta_rad = std::asin(std::clamp(a.v_air_body.y() / a.airspeed_m_s, -1.0, 1.0));
    }
  }
  return a;
}

/// The right-hand side from the air data, thrust and mass flow `a` at (s, in).
TranslationRate rate_from_air(const ForceModel& f, const TranslationState& s, const TranslationInputs& in,
                              const AirState& a, Table::Point& mach_at) noexcept {
  Eigen::Vector3d force_body(a.thrust_n, 0.0, 0.0);
  if (f.atmosphere) force_body += aero_force_body(f, a, mach_at);
  TranslationRate d;
  d.r_dot = s.v;
  d.v_dot = gravity(s.r, f.earth) + in.C_IB * force_body / s.mass;
  d.m_dot = -a.mass_flow_kg_s;
  return d;
}

/// translation_rate() with the wind given as north, east, down components (zero: calm).
/// `mach_at`: the Mach table's segment, in: a hint (a previous stage's), out: this Mach's.
TranslationRate rate_ned(const ForceModel& f, const TranslationState& s, const TranslationInputs& in,
                         const Eigen::Vector3d& w_ned, bool has_wind, AirState* air, Table::Point& mach_at) noexcept {
  const AirState a = air_ned(f, s, in, w_ned, has_wind);
  const TranslationRate d = rate_from_air(f, s, in, a, mach_at);
  if (air) *air = a;
  return d;
}

}  // namespace

Eigen::Vector3d aero_force_body(const ForceModel& f, const AirState& a, Table::Point& mach_at) noexcept {
  mach_at = f.aero.locate(a.mach, mach_at);  // the same Point as without the hint, found in O(1)
  const Table::Point& p = mach_at;
  const double qs = a.qbar_pa * f.reference_area_m2;
  const Eigen::Vector3d& k = f.aero_scale;  // C_A, C_N, C_Y multipliers (1: exact nominal)
  return qs * Eigen::Vector3d(-(f.aero.at(kCA, p) * k.x()), (f.aero.at(kCYbeta, p) * k.z()) * a.beta_rad,
                              -(f.aero.at(kCNalpha, p) * k.y()) * a.alpha_rad);
}

TranslationRate translation_rate(const ForceModel& f, const TranslationState& s, double /*t*/,
                                 const TranslationInputs& in, AirState* air) noexcept {
  // the Earth's rotation angle omega t does not enter: see rate_ned()
  const bool has_wind = f.atmosphere && !in.wind.isZero(0.0);
  Table::Point mach_at;
  return rate_ned(f, s, in, has_wind ? wind_ned(f, in.wind) : Eigen::Vector3d::Zero(), has_wind, air, mach_at);
}

TranslationRate translation_rate(const ForceModel& f, const TranslationState& s, const TranslationInputs& in,
                                 const AirState& air) noexcept {
  Table::Point mach_at;
  return rate_from_air(f, s, in, air, mach_at);
}

AirState air_at(const ForceModel& f, const TranslationState& s, const TranslationInputs& in) noexcept {
  const bool has_wind = f.atmosphere && !in.wind.isZero(0.0);
  return air_ned(f, s, in, has_wind ? wind_ned(f, in.wind) : Eigen::Vector3d::Zero(), has_wind);
}

void rk4_step_sampled(TranslationState& s, const ForceModel& f, const TranslationRate& k1,
                      const std::array<TranslationInputs, 3>& in, double h) noexcept {
  const double hh = 0.5 * h;
  Table::Point mach_at;  // stage 2 searches the Mach table, stages 3-4 start from its segment
  auto rate = [&](const TranslationState& x, const TranslationInputs& u) {
    const bool has_wind = f.atmosphere && !u.wind.isZero(0.0);
    return rate_ned(f, x, u, has_wind ? wind_ned(f, u.wind) : Eigen::Vector3d::Zero(), has_wind, nullptr, mach_at);
  };
  TranslationState x{s.r + hh * k1.r_dot, s.v + hh * k1.v_dot, s.mass + hh * k1.m_dot};
  const TranslationRate k2 = rate(x, in[1]);
  x = TranslationState{s.r + hh * k2.r_dot, s.v + hh * k2.v_dot, s.mass + hh * k2.m_dot};
  const TranslationRate k3 = rate(x, in[1]);
  x = TranslationState{s.r + h * k3.r_dot, s.v + h * k3.v_dot, s.mass + h * k3.m_dot};
  const TranslationRate k4 = rate(x, in[2]);
  const double h6 = h / 6.0;
  s.r += h6 * (k1.r_dot + 2.0 * k2.r_dot + 2.0 * k3.r_dot + k4.r_dot);
  s.v += h6 * (k1.v_dot + 2.0 * k2.v_dot + 2.0 * k3.v_dot + k4.v_dot);
  s.mass += h6 * (k1.m_dot + 2.0 * k2.m_dot + 2.0 * k3.m_dot + k4.m_dot);
}

void rk4_step(TranslationState& s, const ForceModel& f, const TranslationInputs& in, double /*t*/, double h,
              AirState* air) noexcept {
  // the wind is held over the step: rotated to north, east, down once
  const bool has_wind = f.atmosphere && !in.wind.isZero(0.0);
  const Eigen::Vector3d w = has_wind ? wind_ned(f, in.wind) : Eigen::Vector3d::Zero();
  const double hh = 0.5 * h;
  Table::Point mach_at;  // stage 1 searches the Mach table, stages 2-4 start from its segment
  const TranslationRate k1 = rate_ned(f, s, in, w, has_wind, air, mach_at);
  TranslationState x{s.r + hh * k1.r_dot, s.v + hh * k1.v_dot, s.mass + hh * k1.m_dot};
  const TranslationRate k2 = rate_ned(f, x, in, w, has_wind, nullptr, mach_at);
  x = TranslationState{s.r + hh * k2.r_dot, s.v + hh * k2.v_dot, s.mass + hh * k2.m_dot};
  const TranslationRate k3 = rate_ned(f, x, in, w, has_wind, nullptr, mach_at);
  x = TranslationState{s.r + h * k3.r_dot, s.v + h * k3.v_dot, s.mass + h * k3.m_dot};
  const TranslationRate k4 = rate_ned(f, x, in, w, has_wind, nullptr, mach_at);
  const double h6 = h / 6.0;
  s.r += h6 * (k1.r_dot + 2.0 * k2.r_dot + 2.0 * k3.r_dot + k4.r_dot);
  s.v += h6 * (k1.v_dot + 2.0 * k2.v_dot + 2.0 * k3.v_dot + k4.v_dot);
  s.mass += h6 * (k1.m_dot + 2.0 * k2.m_dot + 2.0 * k3.m_dot + k4.m_dot);
}

}  // namespace thetad::verify
