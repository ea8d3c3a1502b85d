// Translational dynamics (translation.hpp): exact answers.
//  - vacuum, no thrust: specific orbital energy (with the J2 potential) and the polar angular
//    momentum are invariants of the flow; RK4's drift over one orbit, its order by halving
//    the step, and the drift at the simulation's 5 ms step; the same through
//    rk4_step_sampled() (the closed loop's integrator) at its 40 ms step with the inputs held;
//  - constant thrust in vacuum without gravity: the rocket equation (rk4_step at 5 ms,
//    rk4_step_sampled at 40 ms);
//  - air_at() is translation_rate()'s air data;
//  - frames and forces: a vehicle at rest on the pad has zero air-relative velocity, gravity
//    is minus the gradient of its potential, the force directions.
#include "thetad/verify/translation.hpp"

#include <gtest/gtest.h>

#include "tolerance.hpp"

#include <cmath>
#include <limits>
#include <iostream>
#include <numbers>

namespace {

using namespace thetad::verify;
namespace tol = thetad::test::tol;
constexpr double kPi = std::numbers::pi;

ForceModel vacuum_model(const EarthModel& e) {
  ForceModel f;
  f.earth = e;
  f.atmosphere = false;
  f.aero = Table({0.0, 1.0}, {{0.0, 0.0}, {0.0, 0.0}, {0.0, 0.0}});
  return f;
}

struct Orbit {
  TranslationState s0;
  double period = 0;
};

// A 400 km x ~1000 km orbit inclined 51.6 deg (so that J2 acts on every component).
Orbit test_orbit(const EarthModel& e) {
  Orbit o;
  const double r = e.radius_m + 400e3;
  const double inc = 51.6 * kPi / 180.0;
  const double v = 1.02 * std::sqrt(e.mu / r);
  o.s0.r = Eigen::Vector3d(r, 0.0, 0.0);
  o.s0.v = Eigen::Vector3d(0.0, v * std::cos(inc), v * std::sin(inc));
  o.s0.mass = 1000.0;
  const double a = 1.0 / (2.0 / r - v * v / e.mu);  // vis-viva
  o.period = 2.0 * kPi * std::sqrt(a * a * a / e.mu);
  return o;
}

double energy(const TranslationState& s, const EarthModel& e) { return 0.5 * s.v.squaredNorm() + gravity_potential(s.r, e); }

// The closed loop's step (docs/design.md §16, multi-rate coupling): stage 1's rate from
// translation_rate(), the inputs at t + h/2 and t + h from the caller -- here held at `in`.
void sampled_step(TranslationState& s, const ForceModel& f, const TranslationInputs& in, double t, double h) {
  const TranslationRate k1 = translation_rate(f, s, t, in);
  rk4_step_sampled(s, f, k1, {in, in, in}, h);
}

// The closed loop's translation step: 8 rotational steps of 5 ms (docs/design.md §16).
constexpr double kSampledStep = 8 * 0.005;

// Per-step rounding of the energy, relative to |E0| (OrbitInvariantsAtTheSimulationStep): the
// update r += h/6 (...), v += ... rounds each component once relative to |r|, |v| and the four
// stages' sums a few times; E = v^2/2 + U is perturbed by at most k eps relative per step with
// k = 8 (two vectors of three components plus the stage sums, as counted).
constexpr double kEnergyRoundingPerStep = 8.0;
// Over n steps: linearly, k eps n in the worst case (every rounding the same sign); as a
// random walk of n increments each at most k eps (so of standard deviation <= k eps), 3
// standard deviations are 3 k eps sqrt(n). The drift measured is of the random walk's size
// (0.4 eps sqrt(n) at 5 ms), far below the worst case, so the random-walk bound is asserted.
double energy_rounding_random_walk(double n) { return tol::bound(3.0 * kEnergyRoundingPerStep * std::sqrt(n), 1.0); }
double energy_rounding_worst_case(double n) { return tol::bound(kEnergyRoundingPerStep * n, 1.0); }

struct Drift {
  double energy = 0, hz = 0, h = 0;  // relative to |E0|, |h0|
};

// `sampled`: step with sampled_step() (and, if `held_vs_sampled` is given, compare every step
// with rk4_step() from the same state: the worst |difference| / (k eps |r|), / (k eps |v|)).
Drift fly_one_orbit(const EarthModel& e, long steps, double fraction = 1.0, bool sampled = false,
                    tol::RatioTracker* held_vs_sampled = nullptr) {
  const Orbit o = test_orbit(e);
  const ForceModel f = vacuum_model(e);
  const TranslationInputs in;  // throttles 0
  TranslationState s = o.s0;
  const double h = o.period / static_cast<double>(steps);
  const long n = std::lround(fraction * static_cast<double>(steps));
  for (long k = 0; k < n; ++k) {
    const double t = static_cast<double>(k) * h;
    if (!sampled) {
      rk4_step(s, f, in, t, h);
      continue;
    }
    TranslationState held = s;
    rk4_step(held, f, in, t, h);
    sampled_step(s, f, in, t, h);
    if (held_vs_sampled != nullptr) {
      // With the inputs held, rk4_step_sampled() evaluates rk4_step()'s expressions (k1 is
      // translation_rate()'s, stages 2-4 see the same inputs), so the two agree to the
      // rounding of the final update: r += h/6 (k1 + 2 k2 + 2 k3 + k4) is a four-term sum, a
      // scaling and an addition, k = 4 roundings relative to |r| (and |v|), should a compiler
      // order or contract them differently in the two functions.
      held_vs_sampled->add((held.r - s.r).norm(), tol::bound(4.0, s.r.norm()));
      held_vs_sampled->add((held.v - s.v).norm(), tol::bound(4.0, s.v.norm()));
      held_vs_sampled->add(std::abs(held.mass - s.mass), tol::bound(4.0, s.mass));
    }
  }
  const Eigen::Vector3d h0 = o.s0.r.cross(o.s0.v), h1 = s.r.cross(s.v);
  const double e0 = energy(o.s0, e);
  return Drift{std::abs(energy(s, e) - e0) / std::abs(e0), std::abs(h1.z() - h0.z()) / h0.norm(), (h1 - h0).norm() / h0.norm()};
}

TEST(Translation, OrbitInvariantsConvergeAtFourthOrder) {
  const EarthModel e;  // with J2: energy and h_z are invariants (axisymmetric, time-invariant field)
  EarthModel kepler = e;
  kepler.j2 = 0.0;  // without: the whole angular momentum vector
  // Steps of ~60, 30, 15 s over a ~98 min orbit: truncation dominates rounding by far.
  const long n[3] = {96, 192, 384};
  Drift d[3], dk[3];
  for (int i = 0; i < 3; ++i) {
    d[i] = fly_one_orbit(e, n[i]);
    dk[i] = fly_one_orbit(kepler, n[i]);
  }
  for (int i = 0; i < 3; ++i) {
    std::cout << "  h = T/" << n[i] << ": energy drift " << d[i].energy << ", h_z drift " << d[i].hz
              << "; Kepler |h| drift " << dk[i].h << "\n";
  }
  // Classical RK4 has global error O(h^4), so the drift of an invariant falls at least 16-fold
  // per halving of the step: observed order log2(d_i / d_{i+1}) >= 3.7 (0.3 below 4 for the
  // O(h^5) term's share, a relative (n h) ~ 0.06 at 60 s, n the mean motion). Measured: 5.0 for
  // all three after a whole orbit -- the h^4 part of an invariant's error is periodic in the
  // orbit's phase and returns to zero after a full revolution (after 1/4, 1/2, 3/4 of one the
  // order measured is 4.4-4.6), leaving the secular O(h^5). An order above 5.3 would mean the
  // drift is not truncation at all, so that is bounded too.
  for (int i = 0; i + 1 < 3; ++i) {
    const double order_e = std::log2(d[i].energy / d[i + 1].energy);
    const double order_hz = std::log2(d[i].hz / d[i + 1].hz);
    const double order_h = std::log2(dk[i].h / dk[i + 1].h);
    std::cout << "  order (energy, h_z, Kepler |h|) " << order_e << ", " << order_hz << ", " << order_h << "\n";
    for (double order : {order_e, order_hz, order_h}) {
      EXPECT_GE(order, 3.7);
      EXPECT_LE(order, 5.3);
    }
  }
}

TEST(Translation, OrbitInvariantsAtTheSimulationStep) {
  const EarthModel e;
  const Orbit o = test_orbit(e);
  // 5 ms steps: the truncation part of the drift, extrapolated at order 4 (the method's; the
  // measured 5 would give less) from the 15 s run (above), is ~(0.005/15)^4 ~ 1e-14 of that
  // run's drift, i.e. < 1e-23: rounding is what is left, kEnergyRoundingPerStep eps per step,
  // accumulated as a random walk (energy_rounding_random_walk; the linear worst case is printed).
  const long steps = std::lround(o.period / 0.005);
  const double n = static_cast<double>(steps);
  const Drift coarse = fly_one_orbit(e, 384);
  const double truncation = coarse.energy * std::pow((o.period / n) / (o.period / 384.0), 4);
  const double bound = truncation + energy_rounding_random_walk(n);
  const double bound2 = truncation / 16.0 + energy_rounding_random_walk(2.0 * n);
  const Drift d = fly_one_orbit(e, steps);
  const Drift d2 = fly_one_orbit(e, 2 * steps);
  std::cout << "  h = 5 ms (" << steps << " steps): energy drift " << d.energy << ", h_z drift " << d.hz
            << "; bound " << bound << " (random walk; linear worst case " << truncation + energy_rounding_worst_case(n)
            << "); h = 2.5 ms: " << d2.energy << ", " << d2.hz << "; bound " << bound2 << "\n";
  EXPECT_LE(d.energy, bound);
  EXPECT_LE(d.hz, bound);
  EXPECT_LE(d2.energy, bound2);
}

TEST(Translation, SampledStepIsTheHeldStepAndKeepsTheOrbitInvariantsAt40ms) {
  // rk4_step_sampled() with the inputs held at the closed loop's 40 ms step: every step equal
  // to rk4_step()'s from the same state (fly_one_orbit: k = 4), and the invariants' drift
  // over one orbit within the truncation, extrapolated at order 4 from the 15 s run
  // ((0.04 / 15)^4 ~ 5e-11 of its drift), plus the random walk of the per-step rounding.
  const EarthModel e;
  const Orbit o = test_orbit(e);
  const long steps = std::lround(o.period / kSampledStep);
  const double n = static_cast<double>(steps);
  const Drift coarse = fly_one_orbit(e, 384);
  const double truncation = coarse.energy * std::pow((o.period / n) / (o.period / 384.0), 4);
  const double bound = truncation + energy_rounding_random_walk(n);
  tol::RatioTracker held("rk4_step_sampled vs rk4_step, per step");
  const Drift d = fly_one_orbit(e, steps, 1.0, true, &held);
  std::cout << "  sampled, h = " << o.period / n << " s (" << steps << " steps): energy drift " << d.energy
            << ", h_z drift " << d.hz << "; bound " << bound << " (truncation " << truncation << ")\n  "
            << held.summary() << "\n";
  EXPECT_LE(held.worst(), 1.0) << held.summary();
  EXPECT_LE(d.energy, bound);
  EXPECT_LE(d.hz, bound);
}

// Constant thrust along body x, no gravity, no air: v(t) = Isp g0 ln(m0 / m(t)) exactly,
// m(t) = m0 - mdot t; flown for 180 s with step h by rk4_step() or (`sampled`) by
// rk4_step_sampled() with the inputs held.
void rocket_equation(double h, bool sampled) {
  ForceModel f = vacuum_model(EarthModel::none());
  f.thrust_vac_n = 0.25 * 2.368e6;
  f.isp_vac_s = 476.6;
  f.dry_mass_kg = 30000.0;
  TranslationInputs in;
  in.throttle = {1.0, 1.0, 1.0, 1.0};
  TranslationState s;
  s.r = Eigen::Vector3d(7e6, 0.0, 0.0);
  s.mass = 129000.0;
  const double m0 = s.mass, F = 4.0 * f.thrust_vac_n, mdot = F / (f.isp_vac_s * kStandardGravity);
  const double T = 180.0;
  const long steps = std::lround(T / h);
  for (long k = 0; k < steps; ++k) {
    if (sampled) {
      sampled_step(s, f, in, static_cast<double>(k) * h, h);
    } else {
      rk4_step(s, f, in, static_cast<double>(k) * h, h);
    }
  }
  const double m1 = m0 - mdot * T;
  const double dv = f.isp_vac_s * kStandardGravity * std::log(m0 / m1);
  // m' is constant: RK4 integrates it exactly; each step rounds m once (relative eps).
  EXPECT_NEAR(s.mass, m1, tol::bound(static_cast<double>(steps), m0));
  // v' = F / m(t) depends on t only: RK4 is Simpson's rule, error per step h^5/2880 |f''''|,
  // f'''' = 24 F mdot^4 / m^5 <= 24 F mdot^4 / m1^5; plus rounding of v (k = 4 per step:
  // the stage sum and the update, relative to |v|), summed linearly over the steps: v grows
  // monotonically and its rounding is not a random walk (measured at 5 ms: 0.14 eps |v| per
  // step on average, above the 3 eps |v| sqrt(n) of one).
  const double simpson = T * std::pow(h, 4) / 2880.0 * 24.0 * F * std::pow(mdot, 4) / std::pow(m1, 5);
  const double bound = simpson + tol::bound(4.0 * static_cast<double>(steps), dv);
  std::cout << "  rocket equation, " << (sampled ? "rk4_step_sampled" : "rk4_step") << " h = " << h << " s: dv = " << dv
            << " m/s, error " << std::abs(s.v.x() - dv) << " (bound " << bound << ", Simpson " << simpson << ")\n";
  EXPECT_NEAR(s.v.x(), dv, bound);
  EXPECT_EQ(s.v.y(), 0.0);
  EXPECT_EQ(s.v.z(), 0.0);
}

TEST(Translation, RocketEquationInVacuumWithoutGravity) { rocket_equation(0.005, false); }
TEST(Translation, RocketEquationThroughTheSampledStepAt40ms) { rocket_equation(kSampledStep, true); }

// limit_to_propellant (docs/design.md §16, "Depletion"): phi = min(1, left / (h mdot)) with
// set_thrust's mass flow sum(k) T_vac / (Isp g0); the throttles scaled by it. Exact cases:
// enough propellant (phi = 1, throttles untouched), 30 % of the step's burn left, none or a
// non-finite mass (0). With 30 % left: the mass m = m_dry + 0.3 h mdot is rounded once when it
// is formed (eps/2 m); m - m_dry is then exact (Sterbenz: within a factor 2), so phi carries
// eps m / (2 h mdot) = 1.2e-12 plus a few roundings of the burn and the division (k = 8 of
// 0.3); the burn at the scaled throttles the same times h mdot.
TEST(Translation, PropellantLimitScalesTheThrottlesToTheRestOfTheBurn) {
  ForceModel f;
  f.thrust_vac_n = 5.9e5;
  f.isp_vac_s = 450.0;
  f.dry_mass_kg = 3.0e4;
  const std::array<double, 4> k0{1.0, 0.8, 1.0, 0.0};
  const double h = 0.005, mdot = (1.0 + 0.8 + 1.0) * f.thrust_vac_n / (f.isp_vac_s * kStandardGravity);
  std::array<double, 4> k = k0;
  EXPECT_EQ(limit_to_propellant(f, f.dry_mass_kg + 2.0 * h * mdot, h, k), 1.0);
  EXPECT_EQ(k, k0);
  k = k0;
  const double m = f.dry_mass_kg + 0.3 * h * mdot;
  const double phi = limit_to_propellant(f, m, h, k);
  const double phi_tol = thetad::test::tol::bound(0.5, m) / (h * mdot) + thetad::test::tol::bound(8.0, 0.3);
  EXPECT_NEAR(phi, 0.3, phi_tol);
  for (std::size_t j = 0; j < 4; ++j) EXPECT_EQ(k[j], k0[j] * phi) << j;
  // the scaled step burns the rest: h sum(k) T_vac / (Isp g0) = 0.3 h mdot
  const double burned = h * (k[0] + k[1] + k[2] + k[3]) * f.thrust_vac_n / (f.isp_vac_s * kStandardGravity);
  EXPECT_NEAR(burned, 0.3 * h * mdot, phi_tol * h * mdot + thetad::test::tol::bound(8.0, 0.3 * h * mdot));
  for (const double m : {f.dry_mass_kg, f.dry_mass_kg - 1.0, std::numeric_limits<double>::quiet_NaN()}) {
    k = k0;
    EXPECT_EQ(limit_to_propellant(f, m, h, k), 0.0) << m;
    EXPECT_EQ(k, (std::array<double, 4>{0.0, 0.0, 0.0, 0.0})) << m;
  }
}

TEST(Translation, AirAtIsTranslationRatesAirData) {
  // translation.hpp: air_at() returns "the same values translation_rate() writes to air" --
  // the same computation on the same inputs, so equal bit for bit. A state that sets every
  // field: 30 km up, burning, moving through a wind, body rotated.
  ForceModel f;
  f.thrust_vac_n = 5.9e5;
  f.exit_area_m2 = 1.2;
  f.isp_vac_s = 450.0;
  f.dry_mass_kg = 3.0e4;
  f.reference_area_m2 = 150.0;
  f.aero = Table({0.0, 10.0}, {{0.1, 0.2}, {2.0, 2.5}, {-1.0, -1.5}});
  f.density_scale = 1.05;
  f.wind_azimuth_rad = 0.6;
  const LaunchSite site{34.9, -117.9, 37.0, 0.0};
  TranslationState s;
  s.r = (1.0 + 30e3 / f.earth.radius_m) * launch_position_eci(site, f.earth);
  s.v = Eigen::Vector3d(0.0, 0.0, f.earth.omega).cross(s.r) + launch_to_eci(site) * Eigen::Vector3d(800.0, 30.0, -600.0);
  s.mass = 8.0e4;
  TranslationInputs in;
  in.C_IB = launch_to_eci(site) * Eigen::AngleAxisd(0.7, Eigen::Vector3d(0.1, 1.0, 0.2).normalized()).toRotationMatrix();
  in.throttle = {1.0, 0.8, 1.0, 0.0};
  in.thrust_scale = 0.99;
  in.wind = Eigen::Vector3d(25.0, -10.0, 2.0);
  AirState a;
  (void)translation_rate(f, s, 77.0, in, &a);
  const AirState b = air_at(f, s, in);
  EXPECT_GT(a.qbar_pa, 0.0);
  EXPECT_GT(a.thrust_n, 0.0);
  EXPECT_NE(a.alpha_rad, 0.0);
  EXPECT_NE(a.beta_rad, 0.0);
  EXPECT_EQ(b.altitude_m, a.altitude_m);
  EXPECT_EQ(b.qbar_pa, a.qbar_pa);
  EXPECT_EQ(b.mach, a.mach);
  EXPECT_EQ(b.alpha_rad, a.alpha_rad);
  EXPECT_EQ(b.beta_rad, a.beta_rad);
  EXPECT_EQ(b.airspeed_m_s, a.airspeed_m_s);
  EXPECT_EQ(b.pressure_pa, a.pressure_pa);
  EXPECT_EQ(b.thrust_n, a.thrust_n);
  EXPECT_EQ(b.mass_flow_kg_s, a.mass_flow_kg_s);
  EXPECT_EQ(b.v_air_body, a.v_air_body);
}

TEST(Translation, AtRestOnThePadTheAirIsStill) {
  const EarthModel e;
  const LaunchSite site{34.9, -117.9, 37.0, 0.0};
  TranslationState s;
  s.r = launch_position_eci(site, e);
  s.v = Eigen::Vector3d(0.0, 0.0, e.omega).cross(s.r);  // turning with the Earth
  s.mass = 1.0;
  EXPECT_LE(earth_relative_velocity(s, e).norm(), tol::bound(4.0, s.v.norm()));
  // the launch frame is orthonormal, z points to the centre
  const Eigen::Matrix3d C = launch_to_eci(site);
  EXPECT_LE((C.transpose() * C - Eigen::Matrix3d::Identity()).norm(), tol::bound(16.0, 1.0));
  EXPECT_LE((C.col(2) + s.r.normalized()).norm(), tol::bound(16.0, 1.0));
  EXPECT_NEAR(C.determinant(), 1.0, tol::bound(16.0, 1.0));
}

TEST(Translation, GravityIsMinusTheGradientOfThePotential) {
  const EarthModel e;
  const Eigen::Vector3d r(3.1e6, -4.2e6, 3.9e6);
  const Eigen::Vector3d g = gravity(r, e);
  // Central differences, step d = 1 m (r +- d is exact: integers below 2^53).
  //  - truncation: d^2/6 |U'''|, and |U'''| <= 6 mu / r^4 for the point mass (the third
  //    derivative of 1/r along an axis is (9c - 15c^3)/r^4, c the direction cosine, at most 6
  //    in magnitude), J2 adding ~1e-3 of it: <= d^2 mu / r^4 ~ 2.2e-13 m/s^2 (2e-14 of |g|).
  //  - rounding: gravity_potential() is |r| (3 squares, 2 additions, a square root: <= 3.5 u
  //    relative), mu / |r| (1 u), the bracket (~1, its J2 term's errors ~1e-3 smaller: 1 u)
  //    and their product (1 u): <= 6.5 u |U| per evaluation, twice over the difference and
  //    halved by the 2 d: k eps |U| / d with k = 6.5 u / eps ~ 3.3, taken k = 4;
  //    eps |U| / d ~ 1.4e-8 m/s^2 (1.5e-9 of |g|). gravity()'s own rounding (a few eps |g|,
  //    ~1e-15) is negligible.
  const double d = 1.0, rn = r.norm(), U = std::abs(gravity_potential(r, e));
  const double truncation = d * d * e.mu / std::pow(rn, 4);
  const double bound = tol::bound(4.0, U / d) + truncation;
  tol::RatioTracker worst("-grad U vs g");
  for (int i = 0; i < 3; ++i) {
    Eigen::Vector3d dp = r, dm = r;
    dp[i] += d;
    dm[i] -= d;
    const double grad = (gravity_potential(dp, e) - gravity_potential(dm, e)) / (2.0 * d);
    worst.add(std::abs(-grad - g[i]), bound);
    EXPECT_NEAR(-grad, g[i], bound) << "component " << i;
  }
  std::cout << "  gravity vs -grad U: bound " << bound << " m/s^2 (truncation " << truncation << "); " << worst.summary()
            << "\n";
}

TEST(Translation, ThrustAndAerodynamicForceDirections) {
  ForceModel f;
  f.earth = EarthModel::none();
  f.thrust_vac_n = 1.0e5;
  f.exit_area_m2 = 0.2;
  f.isp_vac_s = 400.0;
  f.reference_area_m2 = 150.0;
  f.aero = Table({0.0, 10.0}, {{0.1, 0.1}, {2.0, 2.0}, {-1.0, -1.0}});
  TranslationState s;
  s.r = Eigen::Vector3d(f.earth.radius_m, 0.0, 0.0);  // sea level
  s.mass = 1.0e4;
  TranslationInputs in;
  in.throttle = {1.0, 0.5, 0.0, 0.0};
  AirState a;
  // at rest: thrust = sum k (T_vac - p0 A_e) along x, mass flow sum k T_vac / (Isp g0)
  TranslationRate r = translation_rate(f, s, 0.0, in, &a);
  EXPECT_NEAR(a.thrust_n, 1.5 * (1.0e5 - 101325.0 * 0.2), tol::bound(8.0, 1.5e5));
  EXPECT_NEAR(r.m_dot, -1.5e5 / (400.0 * kStandardGravity), tol::bound(8.0, 40.0));
  EXPECT_NEAR(r.v_dot.x(), a.thrust_n / s.mass, tol::bound(8.0, 10.0));
  // moving along body x with a positive angle of attack (air from below: w > 0) and sideslip
  // (v > 0): normal force towards -z, side force towards -y, axial towards -x
  in.throttle = {0.0, 0.0, 0.0, 0.0};
  s.v = Eigen::Vector3d(100.0, 5.0, 10.0);
  r = translation_rate(f, s, 0.0, in, &a);
  EXPECT_GT(a.alpha_rad, 0.0);
  EXPECT_GT(a.beta_rad, 0.0);
  EXPECT_LT(r.v_dot.x(), 0.0);
  EXPECT_LT(r.v_dot.y(), 0.0);
  EXPECT_LT(r.v_dot.z(), 0.0);
  EXPECT_NEAR(a.qbar_pa, 0.5 * 1.225 * s.v.squaredNorm(), 1e-4 * a.qbar_pa);  // rho printed to 5 figures
  // ... and their sizes, qbar S [-C_A, C_Y_beta beta, -C_N_alpha alpha] / m (translation.hpp),
  // with C_IB = I (body = ECI axes) and no Earth rotation, so the body air velocity is s.v:
  // alpha = atan2(w, u), beta = asin(v / |v|). The oracle's density is US76 Eq. (42) at sea
  // level from the standard's defining constants, rho0 = p0 M0 / (R* T0) (1.2250 kg/m^3).
  // Rounding: rho (3 roundings here, as many in us76()), qbar (3), q S / m (2), the
  // coefficient times the angle (1) and atan2 / asin (1 ulp each), in each of model and
  // oracle: k = 2 x 10 = 20 relative to the force's size.
  const double rho0 = 101325.0 * 28.9644 / (8.31432e3 * 288.15);
  const double alpha = std::atan2(s.v.z(), s.v.x()), beta = std::asin(s.v.y() / s.v.norm());
  const double qs_m = 0.5 * rho0 * s.v.squaredNorm() * f.reference_area_m2 / s.mass;
  const Eigen::Vector3d expect = qs_m * Eigen::Vector3d(-0.1, -1.0 * beta, -2.0 * alpha);
  tol::RatioTracker worst("aerodynamic acceleration vs qbar S [-C_A, C_Y_beta beta, -C_N_alpha alpha] / m");
  for (int i = 0; i < 3; ++i) {
    worst.add(std::abs(r.v_dot[i] - expect[i]), tol::bound(20.0, expect.norm()));
    EXPECT_NEAR(r.v_dot[i], expect[i], tol::bound(20.0, expect.norm()))
        << "component " << i << ": " << r.v_dot.transpose() << " vs " << expect.transpose();
  }
  std::cout << "  " << worst.summary() << "\n";
}

}  // namespace

// The wind is given in the local downrange frame at the vehicle (Earth-fixed directions).
// translation_rate() forms that frame in ECI from r alone (no Earth rotation angle, no
// trigonometry); the independent construction is downrange_frame_ecef() at the geocentric
// latitude and longitude of r in ECEF at time t, rotated back by C_IE = Rz(omega t). With the
// vehicle still relative to the Earth, the air-relative velocity is minus the wind, so the
// body-axis air velocity is -C_IB^T C_IE C_down w.
TEST(Translation, WindIsRotatedFromTheLocalFrameAtTheVehicle) {
  ForceModel f;
  f.reference_area_m2 = 1.0;
  f.wind_azimuth_rad = 35.3 * kPi / 180.0;
  f.aero = Table({0.0, 10.0}, {{0.0, 0.0}, {0.0, 0.0}, {0.0, 0.0}});
  const double t = 1234.5;
  const double th = f.earth.omega * t;
  for (const auto& [lat_deg, lon_deg] : {std::pair{34.9, -117.9}, std::pair{-60.0, 10.0}, std::pair{80.0, 170.0}}) {
    const double lat = lat_deg * kPi / 180.0, lon = lon_deg * kPi / 180.0;
    const Eigen::Vector3d re = (f.earth.radius_m + 30e3) * Eigen::Vector3d(std::cos(lat) * std::cos(lon),
                                                                         std::cos(lat) * std::sin(lon), std::sin(lat));
    const Eigen::Matrix3d C_IE = Eigen::AngleAxisd(th, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    TranslationState s;
    s.r = C_IE * re;
    s.v = Eigen::Vector3d(0.0, 0.0, f.earth.omega).cross(s.r);  // still relative to the Earth
    s.mass = 1.0;
    TranslationInputs in;
    in.C_IB = Eigen::AngleAxisd(0.3, Eigen::Vector3d(1.0, 2.0, 3.0).normalized()).toRotationMatrix();
    in.wind = Eigen::Vector3d(20.0, -7.0, 3.0);
    AirState a;
    (void)translation_rate(f, s, t, in, &a);
    const Eigen::Vector3d expect = -(in.C_IB.transpose() * C_IE * downrange_frame_ecef(lat, lon, f.wind_azimuth_rad) * in.wind);
    // a few tens of roundings of 21 m/s-sized terms in each construction (frames, two
    // rotations, the Earth-relative velocity |v| ~ 380 m/s cancelling to ulps of it): k = 64
    EXPECT_LE((a.v_air_body - expect).norm(), tol::bound(64.0, s.v.norm() + in.wind.norm()))
        << "lat " << lat_deg << " lon " << lon_deg;
  }
}
