// The 6-DOF truth in the closed loop (sixdof_flight_truth.hpp): the paper's theta-D design
// flies S01 and S05 on it; the loop allocates nothing per step; the run's draws of mass,
// thrust, Isp, aerodynamic force coefficients and density act as the physics says.
#include "thetad/verify/controllers.hpp"
#include "thetad/verify/flight.hpp"
#include "thetad/verify/simulation.hpp"
#include "thetad/verify/sixdof_flight_truth.hpp"
#include "thetad/verify/vehicle.hpp"
#include "thetad/verify/vehicle_6dof.hpp"

#include <gtest/gtest.h>

#include "alloc_counter.hpp"
#include "tolerance.hpp"

#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <memory>

namespace {

using namespace thetad::verify;

const std::vector<Scenario>& catalog() {
  static const std::vector<Scenario> c = load_catalog();
  return c;
}
const Vehicle& vehicle() {
  static const Vehicle v = load_vehicle();
  return v;
}

RunResult fly(const char* id, const Vehicle& v, ControllerKind k = ControllerKind::ThetaD) {
  Scenario s = find_scenario(catalog(), id);
  s.truth = TruthKind::SixDof;
  RunOptions o;
  o.record_history = false;
  const auto controller = make_controller(k, {}, kControlPeriodS);
  return run_scenario(s, v, *controller, o);
}

TEST(SixDofClosedLoop, ThetaDFliesS01AndS05WithinTheirCriteria) {
  ASSERT_TRUE(vehicle().six_dof);
  for (const char* id : {"S01", "S05"}) {
    const RunResult r = fly(id, vehicle());
    std::printf("  %s six_dof: passed %d, cutoff %.2f s, max error %.3f deg, max rate %.3f deg/s\n", id, r.passed,
                r.metrics.cutoff_time_s, r.metrics.max_euler_error_deg, r.metrics.max_body_rate_deg_s);
    for (const auto& c : r.criteria) EXPECT_TRUE(c.passed) << id << ": " << c.name << " = " << c.value << " (limit " << c.limit << ")";
  }
}

TEST(SixDofClosedLoop, TheLoopDoesNotAllocate) {
  // As Flight.TheSimulationLoopDoesNotAllocate for the rotational truth: a run 1.4 times longer
  // (S02: PPO at 30 s) makes exactly as many heap allocations as S01 (all in the set-up).
  auto count = [](const char* id) {
    Scenario s = find_scenario(catalog(), id);
    s.truth = TruthKind::SixDof;
    RunOptions o;
    o.record_history = false;
    const auto controller = make_controller(ControllerKind::ThetaD, {}, kControlPeriodS);
    // The vehicle (and its 6-DOF data) are loaded on first use: load them before counting, as
    // the campaign does (ctest runs this test in its own process, so nothing has loaded them yet).
    const Vehicle& veh = vehicle();
    const std::uint64_t before = thetad::test::malloc_count();
    const RunResult r = run_scenario(s, veh, *controller, o);
    return std::pair<std::uint64_t, double>(thetad::test::malloc_count() - before, r.metrics.cutoff_time_s);
  };
  const auto [n_short, t_short] = count("S01");
  const auto [n_long, t_long] = count("S02");
  EXPECT_GT(t_long, 1.3 * t_short);
  EXPECT_EQ(n_short, n_long);
}

// One S01 flight on the 6-DOF truth with a given draw (run_scenario draws from the scenario).
struct Outcome {
  double cutoff_s = 0, mass_kg = 0, speed_m_s = 0;
  bool depleted = false;
};
Outcome fly_case(Scenario s, const DispersionDraw& d, int translation_steps) {
  s.truth = TruthKind::SixDof;
  RunOptions o;
  o.record_history = false;
  const WindField wind(s.winds, vehicle().max_q_time_s);
  SixDofFlightTruth truth(vehicle(), *vehicle().six_dof, d, wind, initial_body_state(s, d), translation_steps);
  const auto controller = make_controller(ControllerKind::ThetaD, {}, kControlPeriodS);
  Flight f(s, vehicle(), d, truth, *controller, o);
  while (f.running()) {
    if (f.control_cycle().diverged) break;
    f.integrate_period();
  }
  const TranslationState& x = truth.translation_now();  // at the cutoff, between translation steps or not
  // cut off below the target speed: by depletion (the truth's own test, record_cutoff)
  return {truth.time(), x.mass, x.v.norm(), truth.cutoff() && x.v.norm() < truth.translation().cutoff_speed()};
}
Outcome fly_draw(const DispersionDraw& d, const char* id = "S01",
                 int translation_steps = SixDofFlightTruth::kDefaultTranslationSteps) {
  return fly_case(find_scenario(catalog(), id), d, translation_steps);
}

// The draws of DispersionDraw that only the 6-DOF truth reads (dispersed(), docs/design.md §16)
// move the S01 cutoff the way the physics says. The nominal cuts off on the target inertial
// speed with the 1 % propellant reserve left. A heavier lift-off (+0.5 %, all of it dry mass:
// +645 kg, below the 959 kg reserve's worth) or 1 % less thrust accelerates less, so the target
// speed is reached later, with less propellant left (or, if the reserve runs out first, at
// depletion below the target speed: either way later). At equal thrust a 1 % higher Isp burns
// 1 % less propellant per second: the vehicle stays heavier, accelerates less and reaches the
// speed later -- but with more propellant left. A lighter lift-off reaches it earlier.
TEST(SixDofDispersions, MassThrustAndIspMoveTheCutoffTheExpectedWay) {
  const Outcome nom = fly_draw(DispersionDraw{});
  DispersionDraw heavy, light, weak, isp;
  heavy.mass_scale = 1.005;
  light.mass_scale = 0.995;
  weak.thrust_scale = 0.99;
  isp.isp_scale = 1.01;
  const Outcome h = fly_draw(heavy), l = fly_draw(light), w = fly_draw(weak), i = fly_draw(isp);
  auto show = [](const char* what, const Outcome& x) {
    std::printf("  %-14s cutoff %.3f s, %s, mass left %.0f kg, inertial speed %.1f m/s\n", what, x.cutoff_s,
                x.depleted ? "depletion" : "target speed", x.mass_kg, x.speed_m_s);
  };
  show("nominal", nom);
  show("mass x 1.005", h);
  show("mass x 0.995", l);
  show("thrust x 0.99", w);
  show("Isp x 1.01", i);
  ASSERT_FALSE(nom.depleted);
  EXPECT_GT(h.cutoff_s, nom.cutoff_s);
  EXPECT_LT(l.cutoff_s, nom.cutoff_s);
  EXPECT_GT(w.cutoff_s, nom.cutoff_s);
  EXPECT_GT(i.cutoff_s, nom.cutoff_s);
  EXPECT_FALSE(i.depleted);
  // propellant left at cutoff (mass above the run's dry mass)
  const SixDofVehicle& v = *vehicle().six_dof;
  auto left = [&](const Outcome& x, double mass_scale) { return x.mass_kg - (v.gross_mass_kg * mass_scale - v.propellant_kg); };
  EXPECT_LT(left(h, 1.005), left(nom, 1.0));
  EXPECT_LT(left(w, 1.0), left(nom, 1.0));
  EXPECT_GT(left(i, 1.0), left(nom, 1.0));
}

// Depletion (docs/design.md §16, "Depletion"): S05's PPO at 105 s burns to depletion before the
// target speed. The rigid-body step in which the engines run dry burns exactly the propellant
// left (limit_to_propellant) and ends the flight, so the mass at cutoff is the dry mass up to
// rounding, whatever the translation's step (N rigid-body steps, between its nodes the exact
// mass m0 - h mdot sum(throttles)). Rounding: the remaining propellant m - m_dry, its ratio to the
// step's burn and the burn again (3 roundings), the node's or the RK4 stage sum's subtraction
// from m0 (RK4: 6 equal terms summed, 5 roundings, and the update) -- each at most eps/2 of a
// quantity <= m0 (the lift-off mass); k = 16 covers them twice over. Before this limit the step
// that crossed the dry mass burned all of it: 0.45-2.1 kg of propellant that did not exist.
TEST(SixDofClosedLoop, DepletionBurnsExactlyThePropellantLeft) {
  const SixDofVehicle& v = *vehicle().six_dof;
  const double dry = v.gross_mass_kg - v.propellant_kg;
  for (const int n : {1, 2, SixDofFlightTruth::kDefaultTranslationSteps}) {
    const Outcome o = fly_draw(DispersionDraw{}, "S05", n);
    std::printf("  S05, N = %d: cutoff %.3f s, mass %.9f kg (dry %.9f), inertial speed %.2f m/s\n", n, o.cutoff_s,
                o.mass_kg, dry, o.speed_m_s);
    EXPECT_TRUE(o.depleted) << "N = " << n;
    EXPECT_LT(o.speed_m_s, v.cutoff_inertial_velocity_m_s) << "N = " << n;
    EXPECT_NEAR(o.mass_kg, dry, thetad::test::tol::bound(16.0, v.gross_mass_kg)) << "N = " << n;
  }
}

// The depletion between two translation nodes (N = 8: a 40 ms translation step, the flight
// checked for cutoff every 20 ms). A power-pack-out at 105.02 s instead of S05's 105 s moves
// the depletion by half a translation step, so the flight ends in the middle of one, in the
// Taylor state from the node (sixdof_flight_truth.hpp) -- whose stage-1 rate carries the thrust
// of the step's first throttles, also for the steps after the engines ran dry unless the
// throttle change is added. Against N = 2, which ends on a node of its own (10 ms steps): the
// expansion is second order in s <= H = 40 ms, |dv| <= H^2/2 |da/dt| with da/dt <= |a| (|omega| +
// mdot/m) ~ 40 m/s^2 x (0.1 rad/s + 0.015/s) ~ 5 m/s^3: 4e-3 m/s, bound 0.01 m/s. Without the
// throttle correction the N = 8 flight ends 0.36 m/s too fast (measured); with it 1e-4 m/s.
TEST(SixDofClosedLoop, DepletionBetweenTranslationNodesEndsOnTheBurnedImpulse) {
  const SixDofVehicle& v = *vehicle().six_dof;
  const double dry = v.gross_mass_kg - v.propellant_kg;
  Scenario s = find_scenario(catalog(), "S05");
  s.power_pack_out->time_s = 105.02;
  const Outcome e2 = fly_case(s, DispersionDraw{}, 2), e8 = fly_case(s, DispersionDraw{}, 8);
  const double h8 = SixDofFlightTruth::kDefaultTranslationSteps * 0.005;  // N h: the default 40 ms translation step
  const double phase = std::fmod(e8.cutoff_s / h8, 1.0);
  std::printf("  S05, PPO at 105.02 s: cutoff %.3f s (%.2f of a 40 ms step), speed N=2 %.5f, N=8 %.5f m/s\n",
              e8.cutoff_s, phase, e2.speed_m_s, e8.speed_m_s);
  ASSERT_NEAR(phase, 0.5, 0.01) << "the case must end between two 40 ms nodes";
  EXPECT_TRUE(e8.depleted);
  EXPECT_EQ(e2.cutoff_s, e8.cutoff_s);
  EXPECT_NEAR(e8.speed_m_s, e2.speed_m_s, 0.01);
  EXPECT_NEAR(e8.mass_kg, dry, thetad::test::tol::bound(16.0, v.gross_mass_kg));
}

// dispersed(): what each draw does to the vehicle data, exactly (one multiplication each).
TEST(SixDofDispersions, DispersedVehicleScalesTheStatedQuantities) {
  const SixDofVehicle& v = *vehicle().six_dof;
  DispersionDraw d;
  d.mass_scale = 1.02;
  d.thrust_scale = 0.97;
  d.isp_scale = 1.03;
  d.aero_force_scale = Eigen::Vector3d(1.1, 0.9, 1.2);
  d.density_scale = 1.1;
  const SixDofVehicle x = dispersed(v, d);
  EXPECT_EQ(x.gross_mass_kg, v.gross_mass_kg * 1.02);
  EXPECT_EQ(x.propellant_kg, v.propellant_kg);  // the load is unchanged: the dry mass absorbs it
  EXPECT_EQ(x.forces.dry_mass_kg, v.gross_mass_kg * 1.02 - v.propellant_kg);
  EXPECT_EQ(x.forces.thrust_vac_n, v.forces.thrust_vac_n * 0.97);
  EXPECT_EQ(x.forces.exit_area_m2, v.forces.exit_area_m2);
  EXPECT_EQ(x.forces.isp_vac_s, v.forces.isp_vac_s * 1.03);
  EXPECT_EQ(x.forces.aero_scale, Eigen::Vector3d(1.1, 0.9, 1.2));
  EXPECT_EQ(x.forces.density_scale, 1.1);
  DispersionDraw empty;
  empty.mass_scale = 0.5;  // 64.5 t of lift-off mass cannot hold 96 t of propellant
  EXPECT_THROW((void)dispersed(v, empty), std::invalid_argument);
}

// Higher Isp at equal thrust: the mass flow is T_vac / (Isp g0) per quadrant, so over a burn of
// t seconds at full throttle in vacuum the propellant used is 4 T_vac t / (s_I Isp g0) -- exact
// for RK4 (the rate is constant), so the only error is rounding: each of the n steps adds
// h/6 (6 equal terms) to a mass ~1.3e5 kg, a few roundings of it per step (k = 4 n).
TEST(SixDofDispersions, HigherIspAtEqualThrustLowersTheMassFlow) {
  const SixDofVehicle& v = *vehicle().six_dof;
  const double t_burn = 10.0, h = 0.005;
  const long n = std::lround(t_burn / h);
  for (const double s_isp : {1.0, 1.1}) {
    DispersionDraw d;
    d.isp_scale = s_isp;
    SixDofVehicle x = dispersed(v, d);
    x.forces.earth = EarthModel::none();
    x.forces.atmosphere = false;
    TranslationState s;
    s.r = Eigen::Vector3d(x.forces.earth.radius_m, 0.0, 0.0);
    s.mass = x.gross_mass_kg;
    TranslationInputs in;
    in.throttle = {1.0, 1.0, 1.0, 1.0};
    AirState a;
    for (long k = 0; k < n; ++k) rk4_step(s, x.forces, in, static_cast<double>(k) * h, h, &a);
    const double expect = 4.0 * v.forces.thrust_vac_n * t_burn / (s_isp * v.forces.isp_vac_s * kStandardGravity);
    std::printf("  Isp x %.1f: propellant used %.6f kg over %.0f s (4 T t / (Isp g0) = %.6f kg)\n", s_isp,
                x.gross_mass_kg - s.mass, t_burn, expect);
    EXPECT_NEAR(x.gross_mass_kg - s.mass, expect, thetad::test::tol::bound(4.0 * static_cast<double>(n), x.gross_mass_kg));
    EXPECT_EQ(a.thrust_n, 4.0 * v.forces.thrust_vac_n);  // equal thrust: vacuum, no back pressure
  }
}

// Density x 1.1: qbar 1.1 x at the same state (Mach, pressure unchanged); aerodynamic force
// multipliers scale each body-axis component (no thrust, no gravity: v' = F / m along the body
// axes, C_IB = I). Tolerances: a handful of roundings of each quantity (k = 8).
TEST(SixDofDispersions, DensityAndForceCoefficientScalesActOnQbarAndForces) {
  const SixDofVehicle& v = *vehicle().six_dof;
  auto rate = [&](const DispersionDraw& d, AirState& a) {
    SixDofVehicle x = dispersed(v, d);
    x.forces.earth = EarthModel::none();
    TranslationState s;
    s.r = Eigen::Vector3d(x.forces.earth.radius_m + 12e3, 0.0, 0.0);
    s.v = Eigen::Vector3d(400.0, 15.0, 30.0);  // Earth not turning: this is the airspeed
    s.mass = x.gross_mass_kg;
    return translation_rate(x.forces, s, 0.0, TranslationInputs{}, &a);  // zero throttles: no thrust
  };
  AirState a0, a1, a2;
  const TranslationRate r0 = rate(DispersionDraw{}, a0);
  DispersionDraw dens;
  dens.density_scale = 1.1;
  const TranslationRate r1 = rate(dens, a1);
  EXPECT_NEAR(a1.qbar_pa, 1.1 * a0.qbar_pa, thetad::test::tol::bound(8.0, a1.qbar_pa));
  EXPECT_EQ(a1.mach, a0.mach);
  EXPECT_EQ(a1.pressure_pa, a0.pressure_pa);
  EXPECT_LE((r1.v_dot - 1.1 * r0.v_dot).norm(), thetad::test::tol::bound(8.0, r1.v_dot.norm()));
  DispersionDraw coef;
  coef.aero_force_scale = Eigen::Vector3d(1.2, 0.7, 1.5);  // C_A, C_N, C_Y: body x, z, y
  const TranslationRate r2 = rate(coef, a2);
  EXPECT_NEAR(r2.v_dot.x(), 1.2 * r0.v_dot.x(), thetad::test::tol::bound(8.0, std::abs(r2.v_dot.x())));
  EXPECT_NEAR(r2.v_dot.y(), 1.5 * r0.v_dot.y(), thetad::test::tol::bound(8.0, std::abs(r2.v_dot.y())));
  EXPECT_NEAR(r2.v_dot.z(), 0.7 * r0.v_dot.z(), thetad::test::tol::bound(8.0, std::abs(r2.v_dot.z())));
  EXPECT_NE(r0.v_dot.x(), 0.0);
  EXPECT_NE(r0.v_dot.y(), 0.0);
  EXPECT_NE(r0.v_dot.z(), 0.0);
}

// One inertia function for both truths (Vehicle::inertia(p, s), inertia_rate): the table's
// entries times the dispersion, exactly; the rate is the table slope times s times dtau/dt.
TEST(SixDofDispersions, ScaledInertiaIsTheTableInertiaScaledEntryWise) {
  const Vehicle& v = vehicle();
  const Table::Point p = v.trajectory.locate(77.7);
  const Eigen::Vector4d s(1.1, 0.9, 1.05, 1.3);
  const Eigen::Matrix3d J = v.inertia(p, s), J0 = v.inertia(p);
  const Eigen::Matrix3d R = v.inertia_rate(p, s, 0.8), R0 = v.inertia_slope(p);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(J(i, i), J0(i, i) * s[i]);
    EXPECT_EQ(R(i, i), R0(i, i) * s[i] * 0.8);
  }
  EXPECT_EQ(J(0, 2), J0(0, 2) * s[3]);
  EXPECT_EQ(J(2, 0), J(0, 2));
  EXPECT_EQ(R(0, 2), R0(0, 2) * s[3] * 0.8);
  EXPECT_EQ(J(0, 1), 0.0);
  EXPECT_EQ(J(1, 2), 0.0);
}

}  // namespace
