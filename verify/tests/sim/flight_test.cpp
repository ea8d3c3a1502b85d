// Closed-loop ascents in the truth simulation: the paper's three cases with theta-D,
// the vertical-launch singularity, determinism, and the PID baseline.
#include "thetad/verify/simulation.hpp"

#include "thetad/verify/controller_table.hpp"
#include "thetad/verify/controllers.hpp"
#include "thetad/verify/data_dir.hpp"
#include "thetad/verify/design_file.hpp"
#include "thetad/verify/metrics.hpp"
#include "thetad/verify/recorders.hpp"

#include "alloc_counter.hpp"
#include "fly.hpp"
#include "tolerance.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <type_traits>
#include <utility>
#include <numbers>
#include <sstream>
#include <unistd.h>
#include <string>

namespace {

using namespace thetad::verify;
namespace tol = thetad::test::tol;

const std::vector<Scenario>& catalog() {
  static const std::vector<Scenario> c = load_catalog();
  return c;
}

RunResult fly(const std::string& id, ControllerKind k, std::uint64_t seed = 1) {
  RunOptions o;
  o.seed = seed;
  o.record_history = true;
  return thetad::test::fly_scenario(find_scenario(catalog(), id), k, o);
}

// Column `name` of h (by name: the table of history.hpp fixes names, not positions).
std::size_t col(const History& h, const char* name) {
  const auto c = h.column(name);
  EXPECT_TRUE(c.has_value()) << name;
  return c.value_or(0);
}

std::string describe(const RunResult& r) { return dump_json(to_json(r, true)); }

// Paper levels (Sec. V): Euler errors within 2 deg except <= 4 deg around the thrust
// reduction near 150 s, body rates <= 3 deg/s, cutoff ~200 s.
TEST(Flight, ThetaDNominalAscentMeetsThePapersLevels) {
  const RunResult r = fly("S01", ControllerKind::ThetaD);
  EXPECT_TRUE(r.passed) << describe(r);
  EXPECT_FALSE(r.metrics.diverged);
  EXPECT_LE(r.metrics.max_euler_error_deg, 2.0);
  EXPECT_LE(r.metrics.max_euler_error_window_deg, 4.0);
  EXPECT_LE(r.metrics.max_body_rate_deg_s, 3.0);
  EXPECT_NEAR(r.metrics.cutoff_time_s, 200.0, 6.0);
  EXPECT_EQ(r.metrics.controller_failures, 0);
}

TEST(Flight, ThetaDRightInboardElevonLockedAt10DegFrom50sFor30sMeetsThePapersLevels) {
  const RunResult r = fly("S08", ControllerKind::ThetaD);
  EXPECT_TRUE(r.passed) << describe(r);
  EXPECT_LE(r.metrics.max_euler_error_deg, 2.0);
  EXPECT_LE(r.metrics.max_body_rate_deg_s, 3.0);
}

TEST(Flight, ThetaDPowerPackOutAt105sMeetsThePapersLevelsAndStretchesCutoff) {
  const RunResult r = fly("S05", ControllerKind::ThetaD);
  EXPECT_TRUE(r.passed) << describe(r);
  EXPECT_LE(r.metrics.max_euler_error_deg, 2.0);
  EXPECT_LE(r.metrics.max_euler_error_window_deg, 2.0);  // no scheduled reduction after a PPO
  EXPECT_LE(r.metrics.max_body_rate_deg_s, 3.0);
  EXPECT_NEAR(r.metrics.cutoff_time_s, 275.0, 10.0);     // paper: ~200 s -> ~275 s
}

// tan(theta), 1/cos(theta) are infinite at the exact vertical launch attitude; the
// model's pitch guard must keep the commanded torques finite and within the
// vehicle's authority (a few MN m), from the first cycle on.
TEST(Flight, LaunchExactlyAtNinetyDegreesGivesFiniteBoundedTorques) {
  Scenario s = find_scenario(catalog(), "S01");
  ASSERT_EQ(s.initial_pitch_deg, 90.0);
  RunOptions o;
  o.history_rate_hz = 50.0;
  const RunResult r = thetad::test::fly_scenario(s, ControllerKind::ThetaD, o);
  EXPECT_EQ(r.metrics.controller_failures, 0);
  for (double peak : r.metrics.torque_peak_Nm) {
    EXPECT_TRUE(std::isfinite(peak));
    EXPECT_LT(peak, 3e6);
  }
  ASSERT_GT(r.history.rows.size(), 50u);
  // first sample: commanded pitch still vertical (rad -> deg and back: 2 roundings of 90)
  EXPECT_NEAR(r.history.rows[0][col(r.history, "cmd_pitch_deg")], 90.0, tol::bound(2, 90.0));
}

TEST(Flight, SameSeedGivesByteIdenticalMetricsJson) {
  // a dispersed, noisy scenario: the seed drives everything random
  const RunResult a = fly("S40", ControllerKind::ThetaD, 42);
  const RunResult b = fly("S40", ControllerKind::ThetaD, 42);
  const RunResult c = fly("S40", ControllerKind::ThetaD, 43);
  EXPECT_EQ(dump_json(to_json(a)), dump_json(to_json(b)));
  EXPECT_NE(dump_json(to_json(a)), dump_json(to_json(c)));
}

TEST(Flight, PidBaselineFliesTheNominalAscent) {
  const RunResult r = fly("S01", ControllerKind::Pid);
  EXPECT_FALSE(r.metrics.diverged) << describe(r);
  EXPECT_TRUE(r.passed) << describe(r);
}

TEST(Flight, LqrWithT0OnlyFliesTheNominalAscentToCutoff) {
  const RunResult r = fly("S01", ControllerKind::Lqr);
  EXPECT_FALSE(r.metrics.diverged) << describe(r);
  EXPECT_NEAR(r.metrics.cutoff_time_s, 200.0, 6.0);
}

TEST(Flight, HistoryHasTheDocumentedColumnsAtTheRequestedRate) {
  const RunResult r = fly("S01", ControllerKind::ThetaD);
  ASSERT_FALSE(r.history.rows.empty());
  EXPECT_EQ(r.history.columns.front(), "time_s");
  EXPECT_EQ(r.history.rows.front().size(), r.history.columns.size());
  const std::size_t t = col(r.history, "time_s");
  const double dt = r.history.rows[1][t] - r.history.rows[0][t];
  // default 10 Hz: sample times are sums of <= 20 integration steps (200 Hz) of ~0.1 s,
  // u each, and the difference one more: k = 20 on 0.1 s (absolute time <= 1 s here)
  EXPECT_NEAR(dt, 0.1, tol::bound(20, 0.1));
  EXPECT_NEAR(r.history.rows.back()[t], r.metrics.cutoff_time_s, 0.2);
  // one column per effector, named after it (history.hpp), in the allocator's order
  const std::size_t first = col(r.history, "right_flap_deg");
  for (int j = 0; j < kNumEffectors; ++j) {
    EXPECT_EQ(r.history.columns[first + static_cast<std::size_t>(j)],
              std::string(to_string(static_cast<Effector>(j))) + (j < kNumAeroSurfaces ? "_deg" : "_throttle"));
  }
}

// Readers find a column by (quantity, axis) through the one table (history.hpp): each
// column is the only one with its (quantity, index), and the names are the documented ones.
TEST(Flight, EveryHistoryColumnIsFoundByItsQuantityAndAxis) {
  for (const HistoryColumn& c : history_columns()) EXPECT_EQ(history_column_name(c.quantity, c.index), c.name);
  EXPECT_EQ(history_column_name(HistoryQuantity::Sensed, 1), "sensed_pitch_deg");
  EXPECT_EQ(history_column_name(HistoryQuantity::TorqueCommanded, 2), "torque_cmd_N_Nm");
  EXPECT_EQ(history_column_name(HistoryQuantity::SigmaMaxPSdre), "sigma_max_P_sdre");
  EXPECT_EQ(history_column_name(HistoryQuantity::Rate, 3), "");  // no fourth axis
}

TEST(Flight, OneCycleDelayChangesTheResponseAndStillMeetsTheLevels) {
  const RunResult base = fly("S01", ControllerKind::ThetaD);
  const RunResult delayed = fly("S39", ControllerKind::ThetaD);
  ASSERT_EQ(find_scenario(catalog(), "S39").controller_delay_cycles, 1);
  EXPECT_NE(base.metrics.torque_variation_Nm_per_s, delayed.metrics.torque_variation_Nm_per_s);
  EXPECT_TRUE(delayed.passed) << describe(delayed);
}

// The rotational truth's tables are keyed by burn progress: without the throttle-down the
// burn is 187.5 s; a power-pack-out at t_p (before 150 s) at half thrust ends it at
// t_p + 2 (187.5 - t_p). (The 6-DOF truth cuts off on speed: closed_loop_test.cpp.) The cutoff
// is detected at the end of the control period in which tau reaches tau_meco; both ends fall
// on a period boundary, where the rounding of tau's running sum of throttle x h (about 1e-11 s
// below the exact value after 37,500 steps) decides between that period and the next: the
// cutoff time is in [t_end, t_end + one period], t itself k h to one rounding (k = 1 of t).
TEST(Flight, CutoffTimeFollowsTheBurnProgressOfEachThrustSchedule) {
  Scenario s = find_scenario(catalog(), "S01");
  s.truth = TruthKind::Rotational;
  s.thrust_reduction = false;
  RunOptions o;
  o.record_history = false;
  auto expect_cutoff = [&](const Scenario& sc, double t_end) {
    const double t = thetad::test::fly_scenario(sc, ControllerKind::ThetaD, o).metrics.cutoff_time_s;
    const double slack = thetad::test::tol::bound(1.0, t_end + kControlPeriodS);
    EXPECT_GE(t, t_end - slack) << sc.id;
    EXPECT_LE(t, t_end + kControlPeriodS + slack) << sc.id;
  };
  expect_cutoff(s, 187.5);
  Scenario ppo30 = find_scenario(catalog(), "S02");
  ppo30.truth = TruthKind::Rotational;
  ASSERT_DOUBLE_EQ(ppo30.power_pack_out->time_s, 30.0);
  expect_cutoff(ppo30, 30.0 + 2 * (187.5 - 30.0));
}

TEST(Flight, DispersionSeedsDrawDifferentInitialAttitudes) {
  const RunResult a = fly("S38", ControllerKind::ThetaD, 1);
  const RunResult b = fly("S38", ControllerKind::ThetaD, 2);
  ASSERT_FALSE(a.history.rows.empty());
  // the sensed roll/pitch/yaw at the first sample differ between the draws
  bool differ = false;
  for (const char* name : {"sensed_roll_deg", "sensed_pitch_deg", "sensed_yaw_deg"}) {
    const std::size_t c = col(a.history, name);
    differ |= std::abs(a.history.rows[0][c] - b.history.rows[0][c]) > 1e-3;
  }
  EXPECT_TRUE(differ);
}

// docs/design.md §8: theta-D lies between the fixed-gain LQR (T0) and SDRE. After the
// pitch-over (t >= 20 s, away from the launch singularity) its torques must be
// closer to an SDRE shadow's than the LQR's are.
TEST(Flight, ThetaDTorquesAreCloserToSdreThanLqrAfterThePitchOver) {
  auto mean_rel_diff = [](ControllerKind k) {
    const RunResult r = thetad::test::fly_scenario(find_scenario(catalog(), "S01"), k, {}, {}, true);
    EXPECT_TRUE(r.metrics.has_sdre_comparison);
    const std::size_t c = col(r.history, "torque_sdre_rel_diff"), t = col(r.history, "time_s");
    double sum = 0;
    int n = 0;
    for (const auto& row : r.history.rows) {
      if (row[t] >= 20.0) {
        sum += row[c];
        ++n;
      }
    }
    return sum / n;
  };
  const double td = mean_rel_diff(ControllerKind::ThetaD);
  const double lqr = mean_rel_diff(ControllerKind::Lqr);
  EXPECT_LT(td, lqr);
  EXPECT_GT(td, 0.0);  // not identical to SDRE: it is an approximation
}

// The integration loop allocates nothing: a run 1.7 times longer (PPO at 30 s: 345 s
// against 200 s) makes exactly as many heap allocations (all of them in the set-up).
// run_scenario reads no file: the vehicle and the controller are resolved before the count.
// With the history on too: its rows (fed-error columns included,
// FlightController::fed_error) are allocated before the loop.
TEST(Flight, TheSimulationLoopDoesNotAllocate) {
  const Vehicle& vehicle = thetad::test::default_vehicle();
  for (bool history : {false, true}) {
    SCOPED_TRACE(history ? "history on" : "history off");
    auto count = [&vehicle, history](const char* id, ControllerKind k) {
      RunOptions o;
      o.record_history = history;
      const Scenario s = find_scenario(catalog(), id);
      const auto controller = make_controller(k, {}, kControlPeriodS);
      const std::uint64_t before = thetad::test::malloc_count();
      const RunResult r = run_scenario(s, vehicle, *controller, o);
      const std::uint64_t n = thetad::test::malloc_count() - before;
      EXPECT_FALSE(r.metrics.diverged);
      return std::pair<std::uint64_t, double>(n, r.metrics.cutoff_time_s);
    };
    for (ControllerKind k : {ControllerKind::ThetaD, ControllerKind::Pid}) {
      const auto [n_short, t_short] = count("S01", k);
      const auto [n_long, t_long] = count("S02", k);
      EXPECT_GT(t_long, 1.5 * t_short);
      EXPECT_EQ(n_short, n_long);
    }
  }
}

// A campaign flies clones of one synthesized prototype per controller (controllers.hpp): a
// clone starts fresh whatever another one has flown, and make_controller reads the design
// file each time (no process-wide cache: a changed file is a different controller).
ControllerInput tilted_input() {
  ControllerInput in;
  in.t = 20.0;
  in.euler_cmd = Eigen::Vector3d(0.0, 80.0, 0.0) * std::numbers::pi / 180.0;
  in.euler_sensed = in.euler_cmd + Eigen::Vector3d(0.5, -0.8, 0.3) * std::numbers::pi / 180.0;
  in.rate_sensed = Eigen::Vector3d(0.002, -0.004, 0.001);
  in.inertia << 1.6e6, 0, -1.0e5, 0, 4.0e6, 0, -1.0e5, 0, 4.6e6;
  in.velocity = 300.0;
  return in;
}

TEST(Controllers, ClonesOfAPrototypeAreIndependentFreshControllers) {
  const ControllerInput in = tilted_input();
  const auto prototype = make_controller(ControllerKind::ThetaD, {}, 0.02);
  auto flown = prototype->clone();
  Eigen::Vector3d u_flown;
  for (int k = 0; k < 200; ++k) ASSERT_EQ(flown->step(in, u_flown), thetad::ControlStatus::Ok);  // integral state builds up
  auto a = prototype->clone();
  auto b = prototype->clone();
  Eigen::Vector3d ua, ub;
  ASSERT_EQ(a->step(in, ua), thetad::ControlStatus::Ok);
  ASSERT_EQ(b->step(in, ub), thetad::ControlStatus::Ok);
  EXPECT_EQ(ua, ub);
  ASSERT_EQ(flown->step(in, u_flown), thetad::ControlStatus::Ok);
  EXPECT_GT((u_flown - ua).norm(), 1e-6 * ua.norm());  // the integral of 200 cycles shows
}

TEST(Controllers, ChangedDesignFileIsSynthesizedAgain) {
  namespace fs = std::filesystem;
  const fs::path file = fs::temp_directory_path() / ("thetad_cache_design_" + std::to_string(::getpid()) + ".toml");
  std::stringstream text;
  text << std::ifstream(default_design_file()).rdbuf();
  std::string design = text.str();
  std::ofstream(file) << design;
  const ControllerInput in = tilted_input();
  Eigen::Vector3d u1, u2, u3;
  ASSERT_EQ(make_controller(ControllerKind::ThetaD, file, 0.02)->step(in, u1), thetad::ControlStatus::Ok);
  const std::string from = "q_diag = [150.0, 150.0, 150.0", to = "q_diag = [600.0, 600.0, 600.0";
  const auto pos = design.find(from);
  ASSERT_NE(pos, std::string::npos);
  design.replace(pos, from.size(), to);
  const auto t0 = fs::last_write_time(file);
  std::ofstream(file) << design;
  // the same size and the same time stamp: only the bytes differ (a cache keyed by size and
  // mtime would return the stale controller here)
  fs::last_write_time(file, t0);
  ASSERT_EQ(make_controller(ControllerKind::ThetaD, file, 0.02)->step(in, u2), thetad::ControlStatus::Ok);
  ASSERT_EQ(make_controller(ControllerKind::ThetaD, file, 0.02)->step(in, u3), thetad::ControlStatus::Ok);
  fs::remove(file);
  EXPECT_GT((u2 - u1).norm(), 1e-3 * u1.norm());  // 4x the integral weights: another gain
  EXPECT_EQ(u2, u3);
}

// step() reports the law's status (control_status.hpp) and stays noexcept.
static_assert(noexcept(std::declval<FlightController&>().step(std::declval<const ControllerInput&>(),
                                                              std::declval<Eigen::Vector3d&>())),
              "the online control path must be noexcept");
static_assert(std::is_same_v<decltype(std::declval<FlightController&>().step(std::declval<const ControllerInput&>(),
                                                                             std::declval<Eigen::Vector3d&>())),
                             thetad::ControlStatus>);

// Every flown controller, fed a NaN body rate, says NonFiniteInput (not a bare "failed"), holds
// the documented zero torque and allocates nothing on that path; the same input with a finite
// rate is Ok (so the status is the input's doing).
TEST(Controllers, EveryControllerReportsANonFiniteInputAsSuchWithZeroTorqueAndNoAllocation) {
  for (const ControllerInfo& info : controller_table()) {
    SCOPED_TRACE(std::string(info.id));
    const auto c = make_controller(info.kind, {}, kControlPeriodS);
    ControllerInput in = tilted_input();
    Eigen::Vector3d u = Eigen::Vector3d::Constant(1.0);
    ASSERT_EQ(c->clone()->step(in, u), thetad::ControlStatus::Ok);
    EXPECT_TRUE(u.allFinite());
    in.rate_sensed[1] = std::numeric_limits<double>::quiet_NaN();
    u = Eigen::Vector3d::Constant(1.0);
    const std::uint64_t before = thetad::test::malloc_count();
    const thetad::ControlStatus st = c->step(in, u);
    EXPECT_EQ(thetad::test::malloc_count() - before, 0u);
    EXPECT_EQ(st, thetad::ControlStatus::NonFiniteInput) << thetad::to_string(st);
    EXPECT_EQ(u, Eigen::Vector3d::Zero());
  }
}

// A theta-D clone whose statuses are scripted (its torques are the law's): the metrics count
// each non-Ok status under its name, exactly as often as it was returned.
class ScriptedStatus final : public FlightController {
 public:
  explicit ScriptedStatus(std::unique_ptr<FlightController> law) : law_(std::move(law)) {}
  ControllerKind kind() const noexcept override { return law_->kind(); }
  thetad::ControlStatus step(const ControllerInput& in, Eigen::Vector3d& torque) noexcept override {
    thetad::ControlStatus s = law_->step(in, torque);
    ++n_;
    if (n_ % 97 == 0) s = thetad::ControlStatus::NonFiniteModel;
    else if (n_ % 251 == 0) s = thetad::ControlStatus::RiccatiFailed;
    ++returned[static_cast<std::size_t>(s)];
    return s;
  }
  Eigen::Vector3d fed_error() const noexcept override { return law_->fed_error(); }
  std::unique_ptr<FlightController> clone() const override {
    return std::make_unique<ScriptedStatus>(law_->clone());
  }
  std::array<int, 5> returned{};

 private:
  std::unique_ptr<FlightController> law_;
  long n_ = 0;
};

TEST(Metrics, ControllerFailuresAreCountedPerStatusByName) {
  ScriptedStatus c(make_controller(ControllerKind::ThetaD, {}, kControlPeriodS));
  RunOptions o;
  o.record_history = false;
  const RunResult r = run_scenario(find_scenario(catalog(), "S01"), thetad::test::default_vehicle(), c, o);
  using thetad::ControlStatus;
  const auto idx = [](ControlStatus s) { return static_cast<std::size_t>(s); };
  ASSERT_GT(c.returned[idx(ControlStatus::NonFiniteModel)], 0);
  ASSERT_GT(c.returned[idx(ControlStatus::RiccatiFailed)], 0);
  for (const ControlStatus s : kControlStatuses) {
    const int expected = s == ControlStatus::Ok ? 0 : c.returned[idx(s)];
    EXPECT_EQ(r.metrics.controller_failures_by_status[idx(s)], expected) << thetad::to_string(s);
  }
  EXPECT_EQ(r.metrics.controller_failures,
            c.returned[idx(ControlStatus::NonFiniteModel)] + c.returned[idx(ControlStatus::RiccatiFailed)]);
  const nlohmann::json j = to_json(r.metrics)["controller_failures_by_status"];
  EXPECT_EQ(j["NonFiniteModel"], c.returned[idx(ControlStatus::NonFiniteModel)]);
  EXPECT_EQ(j["RiccatiFailed"], c.returned[idx(ControlStatus::RiccatiFailed)]);
  EXPECT_EQ(j["NonFiniteInput"], 0);
  EXPECT_FALSE(j.contains("Ok"));
  EXPECT_FALSE(r.passed);  // controller_failures > 0 fails its criterion
}

// The real chain: a NaN rate-gyro bias reaches theta-D as a NaN body rate every cycle; each
// cycle counts as NonFiniteInput and as nothing else.
TEST(Metrics, ANonFiniteSensorCountsAsNonFiniteInputFailures) {
  Scenario s = find_scenario(catalog(), "S01");
  s.sensors.rate_bias_deg_s[1] = std::numeric_limits<double>::quiet_NaN();
  RunOptions o;
  o.record_history = false;
  const RunResult r = thetad::test::fly_scenario(s, ControllerKind::ThetaD, o);
  using thetad::ControlStatus;
  const auto& by = r.metrics.controller_failures_by_status;
  EXPECT_GT(r.metrics.controller_failures, 0);
  EXPECT_EQ(by[static_cast<std::size_t>(ControlStatus::NonFiniteInput)], r.metrics.controller_failures);
  EXPECT_EQ(to_json(r.metrics)["controller_failures_by_status"]["NonFiniteInput"], r.metrics.controller_failures);
  EXPECT_EQ(by[static_cast<std::size_t>(ControlStatus::NonFiniteModel)] +
                by[static_cast<std::size_t>(ControlStatus::NonFiniteResult)] +
                by[static_cast<std::size_t>(ControlStatus::RiccatiFailed)],
            0);
}

// qbar |alpha| and qbar |beta| in Pa deg, by hand: (3e4 Pa, 2 deg, -1.5 deg) -> 6e4, 4.5e4;
// (1e4, -5, 0.5) -> 5e4, 5e3; (4e4, 0.25, 1.25) -> 1e4, 5e4; a NaN sample is ignored. The
// maxima are the largest products, whichever sample holds them.
TEST(Metrics, AscentLoadIsTheMaxOfQbarTimesTheAbsoluteAngleInPaDeg) {
  constexpr double d = std::numbers::pi / 180.0;
  AscentLoadMax l;
  l.add(3.0e4, 2.0 * d, -1.5 * d);
  l.add(1.0e4, -5.0 * d, 0.5 * d);
  l.add(4.0e4, 0.25 * d, 1.25 * d);
  l.add(std::numeric_limits<double>::quiet_NaN(), 1.0, 1.0);
  // deg -> rad (1 rounding of d, 1 of the product), |.| * qbar, * 180/pi (1 + 1): k = 4 on ~6e4
  EXPECT_NEAR(l.qbar_alpha_pa_deg, 6.0e4, tol::bound(4, 6.0e4));
  EXPECT_NEAR(l.qbar_beta_pa_deg, 5.0e4, tol::bound(4, 5.0e4));
}

// The recorder samples the truth's air data every control cycle over the whole flight: its
// maxima equal those of an independent observer of the same flight; a finite limit is a
// criterion (value <= limit), an infinite one is not judged.
class AirDataLog final : public FlightObserver {
 public:
  void on_cycle(const Flight& f) noexcept override {
    const AirData a = f.truth().air_data();
    qa = std::max(qa, a.qbar * std::abs(a.alpha) * (180.0 / std::numbers::pi));
    qb = std::max(qb, a.qbar * std::abs(a.beta) * (180.0 / std::numbers::pi));
  }
  void on_step(const Flight&, double, bool) noexcept override {}
  void on_period(const Flight&) noexcept override {}
  double qa = 0, qb = 0;
};

TEST(Metrics, AscentLoadMetricsAreTheFlightsMaximaAndJudgedAgainstTheLimits) {
  const Scenario sc = find_scenario(catalog(), "S08");  // the elevon lock: nonzero alpha and beta
  const Vehicle& v = thetad::test::default_vehicle();
  RunOptions o;
  o.record_history = false;
  const DispersionDraw draw = draw_dispersions(sc.dispersions, o.seed);
  const WindField wind(sc.winds, v.max_q_time_s);
  const auto truth = make_truth_model(sc, v, draw, wind);
  const auto c = make_controller(ControllerKind::ThetaD, {}, kControlPeriodS);
  Flight flight(sc, v, draw, *truth, *c, o);
  MetricsRecorder rec(sc.criteria, false);
  AirDataLog log;
  flight.observe(rec);
  flight.observe(log);
  while (flight.running()) {
    if (flight.control_cycle().diverged) break;
    flight.integrate_period();
  }
  const Metrics m = rec.finish(flight.time(), truth->cutoff());
  EXPECT_GT(m.max_qbar_alpha_pa_deg, 0.0);
  EXPECT_GT(m.max_qbar_beta_pa_deg, 0.0);
  EXPECT_EQ(m.max_qbar_alpha_pa_deg, log.qa);
  EXPECT_EQ(m.max_qbar_beta_pa_deg, log.qb);
  EXPECT_EQ(sc.criteria.max_qbar_alpha_pa_deg, default_qbar_angle_limit_pa_deg());  // S08 sets no override
  auto judged = [&m](double alpha_limit, double beta_limit) {
    Criteria c;
    c.max_qbar_alpha_pa_deg = alpha_limit;
    c.max_qbar_beta_pa_deg = beta_limit;
    std::vector<std::pair<std::string, bool>> out;
    for (const auto& r : evaluate_criteria(m, c)) {
      if (r.name.find("qbar") != std::string::npos) out.emplace_back(r.name, r.passed);
    }
    return out;
  };
  using Judged = std::vector<std::pair<std::string, bool>>;
  EXPECT_EQ(judged(2.0 * m.max_qbar_alpha_pa_deg, 0.5 * m.max_qbar_beta_pa_deg),
            (Judged{{"max_qbar_alpha_pa_deg", true}, {"max_qbar_beta_pa_deg", false}}));
  EXPECT_EQ(judged(0.5 * m.max_qbar_alpha_pa_deg, std::numeric_limits<double>::infinity()),
            (Judged{{"max_qbar_alpha_pa_deg", false}}));
  Criteria off = sc.criteria;
  off.max_qbar_alpha_pa_deg = off.max_qbar_beta_pa_deg = std::numeric_limits<double>::infinity();
  for (const auto& r : evaluate_criteria(m, off)) EXPECT_EQ(r.name.find("qbar"), std::string::npos) << r.name;
}

// The [criteria] keys max_qbar_alpha_pa_deg / max_qbar_beta_pa_deg override the default.
TEST(Metrics, AScenarioFileOverridesTheLoadLimits) {
  namespace fs = std::filesystem;
  const fs::path src = data_dir() / "scenarios" / "S01_nominal.toml";
  std::stringstream text;
  text << std::ifstream(src).rdbuf();
  std::string body = text.str();
  const auto pos = body.find("[criteria]");
  ASSERT_NE(pos, std::string::npos);
  body.insert(pos + std::string("[criteria]").size(), "\nmax_qbar_alpha_pa_deg = 1.5e5\nmax_qbar_beta_pa_deg = 9.0e4");
  const fs::path file = fs::temp_directory_path() / ("thetad_qbar_limits_" + std::to_string(::getpid())) / "S01_nominal.toml";
  fs::create_directories(file.parent_path());
  std::ofstream(file) << body;
  const Scenario s = load_scenario(file);
  fs::remove_all(file.parent_path());
  EXPECT_EQ(s.criteria.max_qbar_alpha_pa_deg, 1.5e5);
  EXPECT_EQ(s.criteria.max_qbar_beta_pa_deg, 9.0e4);
  EXPECT_EQ(find_scenario(catalog(), "S01").criteria.max_qbar_alpha_pa_deg, default_qbar_angle_limit_pa_deg());
}

// One controller table (controller_table.hpp): ids parse back to their kind, every kind has
// its entry, and an unknown id is an input error.
TEST(Controllers, TableIdsRoundTripThroughParseAndToString) {
  ASSERT_EQ(controller_table().size(), 4u);
  for (const ControllerInfo& c : controller_table()) {
    EXPECT_EQ(parse_controller(c.id), c.kind);
    EXPECT_EQ(to_string(c.kind), c.id);
    EXPECT_EQ(&controller_info(c.kind), &c);
    EXPECT_EQ(c.colour.size(), 7u);
  }
  EXPECT_EQ(parse_controller("Theta-D"), ControllerKind::ThetaD);
  EXPECT_EQ(find_controller("mpc"), nullptr);
  EXPECT_THROW((void)parse_controller("mpc"), InputError);
}

}  // namespace
