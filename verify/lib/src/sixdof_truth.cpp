// The translational 6-DOF truth component and the guidance-only flight (sixdof_truth.hpp).
#include "thetad/verify/sixdof_truth.hpp"

#include "thetad/verify/truth_model.hpp"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <numbers>

namespace thetad::verify {

namespace {
constexpr double kDeg = std::numbers::pi / 180.0;
}

SixDofTruth::SixDofTruth(const SixDofVehicle& v, double full_throttle_mass_flow)
    : f_(v.forces),
      site_(v.site),
      C_IL_(launch_to_eci(v.site)),
      gross_(v.gross_mass_kg),
      mdot_full_(full_throttle_mass_flow),
      v_cutoff_(v.cutoff_inertial_velocity_m_s) {
  reset();
}

void SixDofTruth::reset() {
  s_.r = launch_position_eci(site_, f_.earth);
  s_.v = Eigen::Vector3d(0.0, 0.0, f_.earth.omega).cross(s_.r);
  s_.mass = gross_;
  air_ = AirState{};
  depleted_ = false;
}

void SixDofTruth::step(const Eigen::Quaterniond& q, const std::array<double, 4>& throttle, const Eigen::Vector3d& wind,
                       double t, double h) noexcept {
  TranslationInputs in;
  in.C_IB = body_to_eci(q);
  in.throttle = throttle;
  in.wind = wind;
  step(in, t, h);
}

void SixDofTruth::step(TranslationInputs in, double t, double h) noexcept {
  if (depleted_) in.throttle.fill(0.0);
  else if (limit_to_propellant(f_, s_.mass, h, in.throttle) < 1.0) depleted_ = true;
  rk4_step(s_, f_, in, t, h, &air_);
}

void SixDofTruth::update_air(const Eigen::Quaterniond& q, const Eigen::Vector3d& wind, double t) noexcept {
  TranslationInputs in;
  in.C_IB = body_to_eci(q);
  in.wind = wind;
  (void)translation_rate(f_, s_, t, in, &air_);
}

namespace {

double schedule_throttle(const Vehicle& veh, const GuidanceOnlyOptions& o, double t) {
  if (o.ppo_time_s >= 0.0 && t >= o.ppo_time_s) return o.ppo_fraction;
  if (!o.thrust_reduction || t < veh.thrust_reduction_time_s) return 1.0;
  const double f = std::min(1.0, (t - veh.thrust_reduction_time_s) / veh.thrust_reduction_ramp_s);
  return 1.0 - (1.0 - veh.thrust_reduction_throttle) * f;
}

FlightSample sample(const SixDofTruth& tr, double t, const Eigen::Vector3d& r0) {
  const AirState& a = tr.air();
  FlightSample s;
  s.t = t;
  s.tau = tr.tau();
  s.altitude_m = a.altitude_m;
  s.relative_speed_m_s = tr.relative_speed();
  s.inertial_speed_m_s = tr.inertial_speed();
  s.mach = a.mach;
  s.qbar_pa = a.qbar_pa;
  s.alpha_deg = a.alpha_rad / kDeg;
  s.beta_deg = a.beta_rad / kDeg;
  s.mass_kg = tr.state().mass;
  const Eigen::Vector3d& r = tr.state().r;
  s.downrange_m = tr.forces().earth.radius_m * std::acos(std::clamp(r.normalized().dot(r0.normalized()), -1.0, 1.0));
  const Eigen::Vector3d vr = earth_relative_velocity(tr.state(), tr.forces().earth);
  s.flight_path_deg = vr.norm() > 0 ? std::asin(std::clamp(vr.dot(r.normalized()) / vr.norm(), -1.0, 1.0)) / kDeg : 90.0;
  return s;
}

}  // namespace

GuidanceOnlyResult guidance_only_flight(const Vehicle& veh, const SixDofVehicle& sd, const GuidanceOnlyOptions& o) {
  const double mdot_full = -veh.trajectory.slope(kMass, 0.5 * veh.tau_meco_s);
  SixDofVehicle v = sd;
  v.gross_mass_kg *= o.mass_scale;
  v.forces.dry_mass_kg = v.gross_mass_kg - sd.propellant_kg;
  SixDofTruth tr(v, mdot_full);
  const Eigen::Vector3d r0 = tr.state().r;
  GuidanceOnlyResult res;
  Table::Point at_v{};
  const Eigen::Vector3d cmd0(0.0, 90.0 * kDeg, 0.0);
  const Eigen::Vector3d still = Eigen::Vector3d::Zero();
  double t = 0.0, next_sample = 0.0;
  Eigen::Quaterniond q = quaternion_from_euler_321(cmd0);
  const long n_max = std::lround(o.max_time_s / o.dt);
  auto done = [&] { return o.stop_at_tau >= 0.0 ? tr.tau() >= o.stop_at_tau || tr.propellant_depleted() : tr.cutoff(); };
  for (long k = 0; k < n_max && !done(); ++k) {
    t = static_cast<double>(k) * o.dt;
    at_v = veh.guidance.locate(tr.relative_speed(), at_v);
    const Eigen::Vector3d cmd = t == 0.0 ? cmd0
                                         : Eigen::Vector3d(veh.guidance.at(kRollCmd, at_v), veh.guidance.at(kPitchCmd, at_v),
                                                           veh.guidance.at(kYawCmd, at_v)) * kDeg;
    q = quaternion_from_euler_321(cmd);
    const double k_thr = schedule_throttle(veh, o, t);
    TranslationInputs in;
    in.C_IB = tr.body_to_eci(q);
    in.throttle = {k_thr, k_thr, k_thr, k_thr};
    in.thrust_scale = o.thrust_scale;
    tr.step(in, t, o.dt);
    if (t >= next_sample - 1e-9) {
      tr.update_air(q, still, t + o.dt);
      res.samples.push_back(sample(tr, t + o.dt, r0));
      next_sample += o.sample_every_s;
    }
    t += o.dt;
  }
  res.cutoff_time_s = t;
  res.depleted = tr.propellant_depleted();
  tr.update_air(q, still, t);
  res.at_cutoff = sample(tr, t, r0);
  return res;
}

std::vector<double> nominal_mach_at(const Vehicle& veh, const SixDofVehicle& sd, const std::vector<double>& t) {
  GuidanceOnlyOptions o;
  o.sample_every_s = o.dt;
  const GuidanceOnlyResult r = guidance_only_flight(veh, sd, o);
  std::vector<double> out;
  out.reserve(t.size());
  for (const double ti : t) {
    // the last sample at or before ti (the pad, t = 0 and Mach 0, before the first)
    auto it = std::upper_bound(r.samples.begin(), r.samples.end(), ti,
                               [](double x, const FlightSample& s) { return x < s.t; });
    if (it == r.samples.end()) {
      out.push_back(r.samples.empty() ? 0.0 : r.samples.back().mach);
      continue;
    }
    const double t0 = it == r.samples.begin() ? 0.0 : std::prev(it)->t;
    const double m0 = it == r.samples.begin() ? 0.0 : std::prev(it)->mach;
    out.push_back(m0 + (ti - t0) / (it->t - t0) * (it->mach - m0));
  }
  return out;
}

}  // namespace thetad::verify
