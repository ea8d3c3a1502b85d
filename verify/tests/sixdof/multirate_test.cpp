// The 6-DOF truth's multi-rate coupling (sixdof_flight_truth.hpp; docs/design.md §16, "Multi-rate
// coupling"): the translation stepped once per N rigid-body steps with its inputs sampled at RK4's
// stage times flies the same flight as the single-rate coupling (N = 1: one translation step per 5
// ms rigid-body step, inputs held), and converges as N falls.
#include "thetad/verify/controllers.hpp"
#include "thetad/verify/flight.hpp"
#include "thetad/verify/simulation.hpp"
#include "thetad/verify/sixdof_flight_truth.hpp"
#include "thetad/verify/vehicle.hpp"

#include <gtest/gtest.h>

#include "fly.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>

namespace {

using namespace thetad::verify;

const std::vector<Scenario>& catalog() { return thetad::test::default_catalog(); }
const Vehicle& vehicle() { return thetad::test::default_vehicle(); }

constexpr double kRad2Deg = 180.0 / 3.14159265358979323846;

// What one flight's translation did: the cutoff, the state there, and the air-data extremes
// the controller and the load metric see (sampled each control period, as MetricsRecorder does).
struct Track {
  double cutoff_s = 0, speed_m_s = 0, altitude_m = 0, mass_kg = 0;
  double max_qbar_pa = 0, max_qbar_alpha = 0, max_err_deg = 0;
  TranslationState at_t;  ///< the translation at t_cmp (before any cutoff)
};

Track fly(const char* id, int translation_steps, double t_cmp, double sim_rate_hz = 200.0) {
  Scenario s = find_scenario(catalog(), id);
  s.truth = TruthKind::SixDof;
  RunOptions o;
  o.record_history = false;
  o.sim_rate_hz = sim_rate_hz;
  const DispersionDraw d = draw_dispersions(s.dispersions, o.seed);
  const WindField wind(s.winds, vehicle().max_q_time_s);
  SixDofFlightTruth truth(vehicle(), *vehicle().six_dof, d, wind, initial_body_state(s, d), translation_steps);
  const auto controller = make_controller(ControllerKind::ThetaD, {}, kControlPeriodS);
  Flight f(s, vehicle(), d, truth, *controller, o);
  Track t;
  while (f.running()) {
    const ControlSample& c = f.control_cycle();
    if (c.diverged) break;
    if (c.t <= t_cmp) t.at_t = truth.translation_now();
    const AirData a = truth.air_data();
    t.max_qbar_pa = std::max(t.max_qbar_pa, a.qbar);
    t.max_qbar_alpha = std::max(t.max_qbar_alpha, a.qbar * std::abs(a.alpha) * kRad2Deg);
    if (c.t >= s.criteria.settle_time_s) t.max_err_deg = std::max(t.max_err_deg, c.err_deg.cwiseAbs().maxCoeff());
    f.integrate_period();
  }
  const TranslationState& x = truth.translation_now();
  t.cutoff_s = truth.time();
  t.speed_m_s = x.v.norm();
  t.altitude_m = truth.air_data().altitude;
  t.mass_kg = x.mass;
  return t;
}

void show(const char* id, int n, const Track& t) {
  std::printf("  %s N=%d: cutoff %.3f s, |v| %.3f m/s, h %.2f m, m %.2f kg, max qbar %.2f Pa, max qbar*alpha %.2f Pa deg, max err %.5f deg\n",
              id, n, t.cutoff_s, t.speed_m_s, t.altitude_m, t.mass_kg, t.max_qbar_pa, t.max_qbar_alpha, t.max_err_deg);
}

TEST(SixDofMultiRate, TranslationStepsMustBeOneOrEven) {
  const Scenario s = find_scenario(catalog(), "S01");
  const DispersionDraw d{};
  const WindField wind(s.winds, vehicle().max_q_time_s);
  for (int bad : {0, -2, 3}) {
    EXPECT_THROW(SixDofFlightTruth(vehicle(), *vehicle().six_dof, d, wind, initial_body_state(s, d), bad),
                 std::invalid_argument)
        << bad;
  }
}

struct Gap {
  double r_m, v_m_s, mass_kg;
};
Gap gap(const Track& a, const Track& b) {
  return {(a.at_t.r - b.at_t.r).norm(), (a.at_t.v - b.at_t.v).norm(), std::abs(a.at_t.mass - b.at_t.mass)};
}

// S01 (nominal), S05 (power-pack-out at 105 s: the burn lengthens) and S29 (a 25 m/s gust at
// max-q: the fastest change of the air data in the catalog), each flown with N = 1, 2, 4, 8
// and compared 10-15 s before cutoff (the cutoff state itself is quantised by the 20 ms
// control period) with N = 2, the finest stage-sampled coupling at h = 5 ms, as the reference
// (that its 10 ms translation step is near the converged coupling: TheTenMillisecondReference...
// below, open loop; the rigid-body step's own error: TheRigidBodyStep... below).
TEST(SixDofMultiRate, StageSampledTranslationConvergesOnTheSingleRateFlight) {
  for (const char* id : {"S01", "S05", "S29"}) {
    const double t_cmp = std::string(id) == "S05" ? 260.0 : 190.0;
    const Track t1 = fly(id, 1, t_cmp), t2 = fly(id, 2, t_cmp), t4 = fly(id, 4, t_cmp), t8 = fly(id, 8, t_cmp);
    show(id, 1, t1);
    show(id, 2, t2);
    show(id, 4, t4);
    show(id, 8, t8);
    const Gap g1 = gap(t1, t2), g4 = gap(t4, t2), g8 = gap(t8, t2);
    for (const auto& [n, g] : {std::pair{1, g1}, std::pair{4, g4}, std::pair{8, g8}}) {
      std::printf("    at %.0f s, N=%d vs N=2: |dr| %.4g m, |dv| %.4g m/s, |dm| %.4g kg\n", t_cmp, n, g.r_m, g.v_m_s, g.mass_kg);
    }
    // Convergence: the gap to the reference grows with the translation step H = N h. The
    // single-rate coupling (N = 1) holds the attitude over each 5 ms step, a first-order lag
    // of h/2 in the thrust direction; the stage-sampled coupling does not, so the default
    // N = 8 must sit closer to the reference than the single-rate flight does -- the
    // multi-rate step removes more discretisation error than it adds (measured: S01 12 mm
    // against 3.9 m).
    static_assert(SixDofFlightTruth::kDefaultTranslationSteps == 8);
    EXPECT_LT(g8.r_m, g1.r_m) << id;
    EXPECT_LT(g8.v_m_s, g1.v_m_s) << id;
    EXPECT_LT(g4.r_m, g8.r_m) << id;
    EXPECT_LT(g4.v_m_s, g8.v_m_s) << id;
    // What the campaign judges: the cutoff lands in the same 20 ms control period (it is
    // detected once a period), and the largest Euler error and q̄|α| -- compared with the 2 deg
    // criterion, 1 % is 0.02 deg -- move by well under 1 % (measured: <= 0.12 % in S29).
    for (const Track* t : {&t2, &t4, &t8}) {
      EXPECT_LE(std::abs(t->cutoff_s - t1.cutoff_s), kControlPeriodS + 1e-9) << id;
      EXPECT_LE(std::abs(t->max_err_deg - t1.max_err_deg), 0.01 * t1.max_err_deg) << id;
      EXPECT_LE(std::abs(t->max_qbar_alpha - t1.max_qbar_alpha), 0.01 * t1.max_qbar_alpha) << id;
    }
    // The throttles enter every translation step as their mean over its rigid-body steps
    // (sixdof_flight_truth.hpp), and the mass flow is linear in them: the propellant burned
    // is the same sum for every N -- also across S05's power-pack-out step -- and agrees to
    // the rounding of a mass of at most 1.29e5 kg updated in each of up to 5.2e4 rigid-body
    // steps to t_cmp (1.29e5 kg x 5.2e4 x eps = 1.5e-6 kg; measured <= 2.4e-7 kg).
    constexpr double kMassRounding = 1.29e5 * 5.2e4 * 2.2e-16;
    EXPECT_LE(g1.mass_kg, kMassRounding) << id;
    EXPECT_LE(g4.mass_kg, kMassRounding) << id;
    EXPECT_LE(g8.mass_kg, kMassRounding) << id;
  }
}

}  // namespace

namespace {

// A finer reference for the translation step alone: at Flight's default h = 5 ms, N = 2 (H =
// 10 ms) is the finest stage-sampled coupling, and a finer rigid-body step (sim_rate_hz, the
// closed-loop test below) moves the flight by its own first-order error, which dominates. Open
// loop -- effectors at zero, full throttle, no controller -- the same truth flown with h = 2.5 ms,
// where N = 2, 4, 16 are H = 5, 10 and 40 ms, isolates the translation step: the steps of the
// closed-loop reference (10 ms) and default (40 ms), and one finer. 15 s from S01's lift-off
// state (low qbar: the uncontrolled, statically unstable vehicle stays near its attitude).
TranslationState open_loop(int translation_steps, double h, double t_end) {
  const Scenario& s = find_scenario(catalog(), "S01");
  const DispersionDraw d{};
  const WindField wind(s.winds, vehicle().max_q_time_s);
  SixDofFlightTruth truth(vehicle(), *vehicle().six_dof, d, wind, initial_body_state(s, d), translation_steps);
  const EffectorVector zero = EffectorVector::Zero();
  const long steps = std::lround(t_end / h);
  for (long k = 0; k < steps; ++k) (void)truth.step(h, 1.0, zero);
  return truth.translation_now();
}

}  // namespace

TEST(SixDofMultiRate, TheTenMillisecondReferenceAgreesWithAFinerOneOpenLoop) {
  const double t_end = 15.0, h = kControlPeriodS / 8;  // 2.5 ms
  const TranslationState h5 = open_loop(2, h, t_end), h10 = open_loop(4, h, t_end), h40 = open_loop(16, h, t_end);
  const double r10 = (h10.r - h5.r).norm(), r40 = (h40.r - h5.r).norm();
  const double v10 = (h10.v - h5.v).norm(), v40 = (h40.v - h5.v).norm();
  // (not asserted: the rigid-body step's own effect, N = 2 at h = 5 ms against h = 2.5 ms)
  const TranslationState coarse = open_loop(2, 2 * h, t_end);
  std::printf("  open loop, %.0f s, h = 2.5 ms: H = 10 ms vs 5 ms |dr| %.4g m |dv| %.4g m/s; H = 40 ms vs 5 ms %.4g m %.4g m/s;"
              " (h = 5 ms vs 2.5 ms at H = 2h: %.4g m)\n",
              t_end, r10, v10, r40, v40, (coarse.r - h5.r).norm());
  // A coupling that converges does so at least at first order in H: err(10 ms) <= err(40 ms) / 4
  // and err(5 ms) <= err(40 ms) / 8, so |H10 - H5| <= (1/4 + 1/8) err(40) and |H40 - H5| >=
  // (1 - 1/8) err(40): |H10 - H5| <= 3/7 |H40 - H5|. The closed-loop test's reference step
  // (10 ms) is then closer to the converged coupling than to the default's by that factor.
  EXPECT_LE(r10, 3.0 / 7.0 * r40);
  EXPECT_LE(v10, 3.0 / 7.0 * v40);
}

// The rigid-body step, closed loop (RunOptions::sim_rate_hz): S01, S29 and S05 flown at 200 (the
// default, h = 5 ms), 400, 800 and 1600 Hz, the translation step H = 10 ms throughout (N = rate /
// 100), compared at the control cycle at 190 s (S05: 260 s; t_cmp 10 ms past it so that the
// time's rounding cannot pick the neighbouring cycle). The torques, the engine throttles (whose
// ramp after 150 s is sampled per step) and the effector positions are held over each
// rigid-body step, so the flight converges at first order in h: errors C h make the three
// coarse solutions' successive gaps halve, p = log2(|x200 - x400| / |x400 - x800|) = 1 + O(h).
// Asserted to 1 +- 0.2: an error that does not shrink with h at first order (per-step
// bookkeeping that assumes 5 ms: tau advanced by 5 ms per step gives p = 0.79 in S29) or a
// change of order falls outside. A defect that is itself first order is not told from the
// hold's error (the running-sum clock that started every event one step late was one; time()
// is k h now, truth_model.hpp). Measured p = 0.99-1.00. The error at the default step, from the
// first-order Richardson estimate e(5 ms) = 8/7 |x200 - x1600|: S01 1.3 m and 0.04 m/s at 190 s
// (mostly the thrust reduction's ramp sampled per step: S05, whose PPO removes it, 8 mm at
// 260 s); in what the campaign judges, the largest Euler error and q̄|α|, at most 0.24 % (S29:
// 0.0039 deg of 1.65 deg) -- asserted below 1 %, as for the translation step above.
TEST(SixDofMultiRate, TheRigidBodyStepConvergesAtFirstOrderClosedLoop) {
  for (const char* id : {"S01", "S29", "S05"}) {
    const double t_cmp = std::string(id) == "S05" ? 260.01 : 190.01;
    std::vector<Track> t;
    for (const int rate : {200, 400, 800, 1600}) t.push_back(fly(id, rate / 100, t_cmp, rate));
    const double d1 = (t[0].at_t.r - t[1].at_t.r).norm(), d2 = (t[1].at_t.r - t[2].at_t.r).norm();
    const double u1 = (t[0].at_t.v - t[1].at_t.v).norm(), u2 = (t[1].at_t.v - t[2].at_t.v).norm();
    const double p_r = std::log2(d1 / d2), p_v = std::log2(u1 / u2);
    const Gap e = gap(t[0], t[3]);
    const double e_err = 8.0 / 7.0 * std::abs(t[0].max_err_deg - t[3].max_err_deg);
    const double e_qa = 8.0 / 7.0 * std::abs(t[0].max_qbar_alpha - t[3].max_qbar_alpha);
    std::printf("  %s: observed order %.3f (position), %.3f (velocity); error at h = 5 ms: %.3g m, %.3g m/s, max error "
                "%.3g deg of %.4f, max qbar*alpha %.3g of %.0f Pa deg\n",
                id, p_r, p_v, 8.0 / 7.0 * e.r_m, 8.0 / 7.0 * e.v_m_s, e_err, t[0].max_err_deg, e_qa, t[0].max_qbar_alpha);
    EXPECT_NEAR(p_r, 1.0, 0.2) << id;
    EXPECT_NEAR(p_v, 1.0, 0.2) << id;
    EXPECT_LE(e_err, 0.01 * t[0].max_err_deg) << id;
    EXPECT_LE(e_qa, 0.01 * t[0].max_qbar_alpha) << id;
    // the same control period (the times differ by the rounding of their sums of h)
    for (const Track& x : t) EXPECT_LE(std::abs(x.cutoff_s - t[0].cutoff_s), 0.5 * kControlPeriodS) << id;
  }
}
