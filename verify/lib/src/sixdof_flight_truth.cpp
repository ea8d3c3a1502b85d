// The 6-DOF truth model (sixdof_flight_truth.hpp; docs/design.md §16).
#include "thetad/verify/sixdof_flight_truth.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace thetad::verify {

SixDofVehicle dispersed(const SixDofVehicle& v, const DispersionDraw& d) {
  SixDofVehicle out = v;
  out.gross_mass_kg = v.gross_mass_kg * d.mass_scale;
  out.forces.dry_mass_kg = out.gross_mass_kg - v.propellant_kg;
  if (!(out.forces.dry_mass_kg > 0.0)) {
    throw std::invalid_argument("6-DOF mass dispersion: lift-off mass x " + std::to_string(d.mass_scale) +
                                " leaves no dry mass below the propellant load");
  }
  out.forces.thrust_vac_n = v.forces.thrust_vac_n * d.thrust_scale;
  out.forces.isp_vac_s = v.forces.isp_vac_s * d.isp_scale;
  out.forces.aero_scale = v.forces.aero_scale.cwiseProduct(d.aero_force_scale);
  out.forces.density_scale = v.forces.density_scale * d.density_scale;
  return out;
}

namespace {
int checked_translation_steps(int n) {
  if (n < 1 || (n > 1 && n % 2 != 0)) {
    throw std::invalid_argument("6-DOF truth: translation_steps must be 1 or an even number >= 2, got " +
                                std::to_string(n));
  }
  return n;
}
}  // namespace

SixDofFlightTruth::SixDofFlightTruth(const Vehicle& vehicle, const SixDofVehicle& six_dof, const DispersionDraw& draw,
                                     const WindField& wind, const RigidBodyState& initial, int translation_steps)
    : v_(vehicle),
      draw_(draw),
      wind_(wind),
      tr_(dispersed(six_dof, draw), -vehicle.trajectory.slope(kMass, 0.5 * vehicle.tau_meco_s)),
      n_tr_(checked_translation_steps(translation_steps)),
      now_(tr_.state()),
      body_(initial),
      mdot_full_(-vehicle.trajectory.slope(kMass, 0.5 * vehicle.tau_meco_s)),
      nominal_thrust_vac_n_(six_dof.forces.thrust_vac_n),
      at_tau_(vehicle.trajectory.locate(0.0)),
      I_start_(vehicle.inertia(at_tau_, draw.inertia_scale)),
      arms_(aero_moment_arms(vehicle, six_dof)),
      C_IB_(tr_.body_to_eci(body_.q)) {}

const Eigen::Vector3d& SixDofFlightTruth::wind_now() const noexcept {
  if (!wind_valid_) {
    wind_now_ = wind_.at(t_, now_.r.norm() - tr_.forces().earth.radius_m);
    wind_valid_ = true;
  }
  return wind_now_;
}

TranslationInputs SixDofFlightTruth::inputs(double throttle, const EffectorVector& position) const noexcept {
  TranslationInputs in;
  in.C_IB = C_IB_;
  for (int j = 0; j < 4; ++j) {
    in.throttle[static_cast<std::size_t>(j)] = throttle * (1.0 + position[kNumAeroSurfaces + j]);
  }
  in.wind = wind_now();
  return in;
}

const AirState& SixDofFlightTruth::air_state() const noexcept {
  // evaluated once per state: the flight computer reads the air data several times a cycle,
  // and the next step() starts from it (advance_translation)
  if (!air_valid_) {
    TranslationInputs in;
    in.C_IB = C_IB_;
    in.wind = wind_now();
    air_ = air_at(tr_.forces(), now_, in);
    air_data_.alpha = air_.alpha_rad;
    air_data_.beta = air_.beta_rad;
    air_data_.qbar = air_.qbar_pa;
    air_data_.mach = air_.mach;
    // navigated Earth-relative speed (the guidance key)
    air_data_.velocity = earth_relative_velocity(now_, tr_.forces().earth).norm();
    air_data_.altitude = air_.altitude_m;
    air_valid_ = true;
  }
  return air_;
}

AirData SixDofFlightTruth::air_data() const noexcept {
  (void)air_state();
  return air_data_;
}

double SixDofFlightTruth::full_thrust() const noexcept {
  const ForceModel& f = tr_.forces();
  // the undispersed engines at the integrated back pressure (0 in vacuum)
  return 4.0 * (nominal_thrust_vac_n_ - air_state().pressure_pa * f.exit_area_m2);
}

Eigen::Matrix3d SixDofFlightTruth::believed_inertia() const noexcept { return v_.inertia(at_tau_); }

bool SixDofFlightTruth::cutoff() const noexcept {
  // SixDofTruth::cutoff() on the state now
  return now_.v.norm() >= tr_.cutoff_speed() || depleted_ || now_.mass <= tr_.forces().dry_mass_kg;
}

AirState SixDofFlightTruth::advance_translation(const TranslationInputs& in, double h) noexcept {
  AirState a;
  if (n_tr_ == 1) {  // single rate: inputs held over one step; stage 1 is the start-of-step air data
    rk4_step(tr_.state(), tr_.forces(), in, t_, h, &a);
    return a;
  }
  // The air data at the step's start depend on the state, the attitude and the wind, all
  // as air_state() saw them if it was evaluated since the last step (in has its C_IB and
  // wind): only the thrust and the mass flow depend on this step's throttles.
  if (air_valid_) {
    a = air_;
    set_thrust(tr_.forces(), now_, in, a);
  }
  if (phase_ == 0) {
    const ForceModel& f = tr_.forces();
    // now_ = tr_.state() here (the translation step's start): air_ was evaluated there
    if (air_valid_) {
      k1_ = translation_rate(f, tr_.state(), in, a);
    } else {
      k1_ = translation_rate(f, tr_.state(), t_, in, &a);
    }
    stage_in_[0] = in;
    // what stage 1 needs to take the step's mean throttle instead of this one (finish_step);
    // the throttles are zero once the propellant is gone (step())
    k1_throttle_ = 0.0;
    for (double k : in.throttle) k1_throttle_ += k;
    thrust_per_throttle_ = in.thrust_scale * (f.thrust_vac_n - a.pressure_pa * f.exit_area_m2);
    mass_flow_per_throttle_ = f.thrust_vac_n / (f.isp_vac_s * kStandardGravity);
    throttle_sum_.fill(0.0);
    dk_sum_ = dk_moment_ = 0.0;
  } else if (!air_valid_) {
    a = air_at(tr_.forces(), now_, in);
  }
  double k_sum = 0.0;
  for (std::size_t j = 0; j < 4; ++j) {
    throttle_sum_[j] += in.throttle[j];
    k_sum += in.throttle[j];
  }
  if (k_sum != k1_throttle_) {  // a throttle step inside the translation step (finish_step)
    dk_sum_ += k_sum - k1_throttle_;
    dk_moment_ += (phase_ + 0.5) * (k_sum - k1_throttle_);
  }
  if (phase_ == n_tr_ / 2) stage_in_[1] = in;
  return a;
}

void SixDofFlightTruth::finish_step(const TranslationInputs& in, double h) noexcept {
  if (n_tr_ == 1) {
    now_ = tr_.state();
    return;
  }
  if (++phase_ == n_tr_) {
    // stage 4's inputs: the attitude and wind at t0 + H
    stage_in_[2] = in;
    stage_in_[2].C_IB = C_IB_;
    const double H = n_tr_ * h;
    const TranslationState& s0 = tr_.state();
    const double alt_end = (s0.r + H * s0.v + 0.5 * H * H * k1_.v_dot).norm() - tr_.forces().earth.radius_m;
    stage_in_[2].wind = wind_.at(t_, alt_end);
    // The throttles are held per rigid-body step (the engine schedule and actuators), so a
    // step change (a power-pack-out) may fall inside the translation step, where sampling
    // them would mis-integrate the burn to first order in H. Every stage takes their mean
    // over the step instead: the propellant burned, linear in the throttle, is then exactly
    // the rigid-body steps' sum (as with N = 1), and the thrust impulse to second order.
    // Stage 1 is corrected by the thrust and mass flow that are linear in the throttle sum.
    std::array<double, 4> mean{};
    double mean_sum = 0.0;
    for (std::size_t j = 0; j < 4; ++j) {
      mean[j] = throttle_sum_[j] / n_tr_;
      mean_sum += mean[j];
    }
    stage_in_[1].throttle = mean;
    stage_in_[2].throttle = mean;
    const double dk = mean_sum - k1_throttle_;
    k1_.v_dot += stage_in_[0].C_IB.col(0) * (dk * thrust_per_throttle_ / s0.mass);
    k1_.m_dot -= dk * mass_flow_per_throttle_;
    rk4_step_sampled(tr_.state(), tr_.forces(), k1_, stage_in_, H);
    now_ = tr_.state();
    phase_ = 0;
    return;
  }
  const double s = phase_ * h;
  const TranslationState& s0 = tr_.state();
  now_.r = s0.r + s * s0.v + (0.5 * s * s) * k1_.v_dot;
  now_.v = s0.v + s * k1_.v_dot;
  if (dk_sum_ != 0.0 || dk_moment_ != 0.0) {
    // Stage 1's rate carries the thrust of the step's first throttles; each later rigid-body
    // step j whose throttle sum differs by dK_j adds c dK_j over [j h, (j + 1) h], c = the
    // thrust per unit throttle along body x at t0 over the mass: velocity c h sum dK_j,
    // position c h sum (s - (j + 1/2) h) dK_j. (A power-pack-out or the depletion step, and
    // the steps after it, between two translation nodes: the state the flight ends in.)
    const Eigen::Vector3d c = stage_in_[0].C_IB.col(0) * (thrust_per_throttle_ / s0.mass);
    now_.v += (h * dk_sum_) * c;
    now_.r += (h * (s * dk_sum_ - h * dk_moment_)) * c;
  }
  // the mass exactly: what the rigid-body steps so far burned at their own throttles (the
  // translation step's end takes the same sum through the mean throttle)
  now_.mass = s0.mass - h * mass_flow_per_throttle_ * burned_throttle();
}

double SixDofFlightTruth::burned_throttle() const noexcept {
  double sum = 0.0;
  for (double k : throttle_sum_) sum += k;
  return sum;
}

Eigen::Vector3d SixDofFlightTruth::step(double h, double throttle, const EffectorVector& position) noexcept {
  // forces and torques at the step's start, held over it
  TranslationInputs in = inputs(throttle, position);
  const double tau0 = (tr_.gross_mass() - now_.mass) / mdot_full_;
  // the propellant limit (docs/design.md §16, "Depletion"): the step in which the engines run
  // dry burns exactly the rest (phi < 1) and ends the flight (cutoff())
  double phi = 0.0;
  if (depleted_) {
    in.throttle.fill(0.0);
  } else {
    phi = limit_to_propellant(tr_.forces(), now_.mass, h, in.throttle);
    depleted_ = phi < 1.0;
  }
  const AirState a = advance_translation(in, h);
  air_valid_ = false;
  wind_valid_ = false;

  // burn progress over the step from the mass flow: inertia at its start, middle and end
  const double dtau = a.mass_flow_kg_s / mdot_full_ * h;
  const Table& tb = v_.trajectory;
  const Eigen::Vector4d& is = draw_.inertia_scale;
  const Table::Point at_mid = tb.locate(tau0 + 0.5 * dtau, at_tau_);
  const Table::Point at_end = tb.locate(tau0 + dtau, at_mid);
  const FactoredInertia I_mid(v_.inertia(at_mid, is));
  const FactoredInertia I_end(v_.inertia(at_end, is));
  const Eigen::Matrix3d I_rate = v_.inertia_rate(at_mid, is, dtau / h);

  // effector torque at the integrated qbar and thrust (per quadrant, at this throttle)
  const ForceModel& f = tr_.forces();
  const double quadrant_thrust = phi * throttle * in.thrust_scale * (f.thrust_vac_n - a.pressure_pa * f.exit_area_m2);
  const EffectivenessMatrix B_true = effectiveness(v_, a.qbar_pa, quadrant_thrust, draw_.effectiveness_scale);
  const Eigen::Vector3d achieved = B_true.lazyProduct(position);  // 3 x 12: inline, not Eigen's gemv kernel
  const double thrust = a.thrust_n;
  Eigen::Vector3d tau_dist(0.0, thrust * (tb.at(kThrustZOffset, at_mid) + draw_.cg_z), -thrust * draw_.cg_y);
  // aerodynamic moment from the integrated state's force (docs/design.md §16, "Aerodynamic moments")
  if (f.atmosphere) tau_dist += aero_moment_body(arms_, aero_force_body(f, a, mach_at_));

  rk4_step(body_, achieved + tau_dist, I_start_, I_mid, I_end, I_rate, h);
  C_IB_ = tr_.body_to_eci(body_.q);
  I_start_ = I_end;
  at_tau_ = at_end;
  t_ = static_cast<double>(++steps_) * h;  // k h, not a running sum (truth_model.hpp)
  finish_step(in, h);
  return achieved;
}

}  // namespace thetad::verify
