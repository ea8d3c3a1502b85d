// Unit tests of the gain-scheduled PID baseline (reference/pid.hpp).
#include <thetad/reference/pid.hpp>

#include "alloc_counter.hpp"
#include "tolerance.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>

namespace {

namespace tol = thetad::test::tol;
using thetad::reference::GainScheduledPid;
using thetad::reference::PidGainTable;
using thetad::reference::PidSettings;
using thetad::reference::PidStatus;
using ::testing::HasSubstr;

PidGainTable two_point_table() {
  PidGainTable t;
  t.breakpoints = {0.0, 100.0};
  t.kp = {std::vector<double>{10, 30}, std::vector<double>{20, 40}, std::vector<double>{30, 50}};
  t.ki = {std::vector<double>{1, 3}, std::vector<double>{2, 4}, std::vector<double>{3, 5}};
  t.kd = {std::vector<double>{5, 15}, std::vector<double>{6, 16}, std::vector<double>{7, 17}};
  return t;
}

TEST(Pid, GainsInterpolateLinearlyBetweenBreakpoints) {
  GainScheduledPid pid(two_point_table(), PidSettings{});
  const auto g = pid.gains_at(25.0);  // a quarter of the way
  EXPECT_DOUBLE_EQ(g.kp[0], 15.0);
  EXPECT_DOUBLE_EQ(g.kp[1], 25.0);
  EXPECT_DOUBLE_EQ(g.kp[2], 35.0);
  EXPECT_DOUBLE_EQ(g.ki[0], 1.5);
  EXPECT_DOUBLE_EQ(g.kd[2], 9.5);
  const auto at_bp = pid.gains_at(100.0);
  EXPECT_DOUBLE_EQ(at_bp.kp[0], 30.0);
}

TEST(Pid, GainsAreClampedOutsideTheTable) {
  GainScheduledPid pid(two_point_table(), PidSettings{});
  EXPECT_DOUBLE_EQ(pid.gains_at(-50.0).kp[0], 10.0);
  EXPECT_DOUBLE_EQ(pid.gains_at(1e9).kp[0], 30.0);
  EXPECT_DOUBLE_EQ(pid.gains_at(1e9).kd[1], 16.0);
}

TEST(Pid, SingleBreakpointTableGivesConstantGains) {
  PidGainTable t;
  t.breakpoints = {5.0};
  t.kp = {std::vector<double>{1}, std::vector<double>{2}, std::vector<double>{3}};
  t.ki = {std::vector<double>{0}, std::vector<double>{0}, std::vector<double>{0}};
  t.kd = {std::vector<double>{4}, std::vector<double>{5}, std::vector<double>{6}};
  GainScheduledPid pid(t, PidSettings{});
  for (double s : {-1.0, 5.0, 99.0}) {
    EXPECT_DOUBLE_EQ(pid.gains_at(s).kp[2], 3.0);
    EXPECT_DOUBLE_EQ(pid.gains_at(s).kd[0], 4.0);
  }
}

TEST(Pid, ControlIsMinusTheSumOfProportionalIntegralAndDerivativeTerms) {
  PidSettings s;
  s.dt = 0.1;
  s.integrator_limit = 10.0;
  GainScheduledPid pid(two_point_table(), s);
  const Eigen::Vector3d e(0.1, -0.2, 0.3), w(0.01, 0.02, -0.03);
  Eigen::Vector3d u;
  ASSERT_EQ(pid.control(e, w, 0.0, u), PidStatus::Ok);
  // integral after one step: dt * e. Each side is 3 products and 2 sums of the terms
  // (plus dt * e and the gain-table lookup: 2 more): 7 roundings of the sum of the terms'
  // magnitudes on each side -> k = 7 (eps = 2u covers both sides).
  const auto pid_tol = [](double a, double b, double c) { return tol::bound(7, std::abs(a) + std::abs(b) + std::abs(c)); };
  EXPECT_NEAR(u[0], -(10 * 0.1 + 1 * 0.01 + 5 * 0.01), pid_tol(10 * 0.1, 1 * 0.01, 5 * 0.01));
  EXPECT_NEAR(u[1], -(20 * -0.2 + 2 * -0.02 + 6 * 0.02), pid_tol(20 * 0.2, 2 * 0.02, 6 * 0.02));
  EXPECT_NEAR(u[2], -(30 * 0.3 + 3 * 0.03 + 7 * -0.03), pid_tol(30 * 0.3, 3 * 0.03, 7 * 0.03));
  ASSERT_EQ(pid.control(e, w, 0.0, u), PidStatus::Ok);
  EXPECT_NEAR(pid.integral()[0], 0.02, tol::bound(3, 0.02));  // two products dt e, one sum
  EXPECT_NEAR(u[0], -(10 * 0.1 + 1 * 0.02 + 5 * 0.01), pid_tol(10 * 0.1, 1 * 0.02, 5 * 0.01));
}

TEST(Pid, IntegratorIsClampedAtItsLimit) {
  PidSettings s;
  s.dt = 1.0;
  s.integrator_limit = 0.25;
  GainScheduledPid pid(two_point_table(), s);
  Eigen::Vector3d u;
  for (int k = 0; k < 10; ++k) ASSERT_EQ(pid.control(Eigen::Vector3d(1, -1, 0.1), Eigen::Vector3d::Zero(), 0, u), PidStatus::Ok);
  EXPECT_DOUBLE_EQ(pid.integral()[0], 0.25);
  EXPECT_DOUBLE_EQ(pid.integral()[1], -0.25);
  EXPECT_DOUBLE_EQ(pid.integral()[2], 0.25);
  pid.reset();
  EXPECT_EQ(pid.integral(), Eigen::Vector3d::Zero());
}

TEST(Pid, NonFiniteInputIsReportedWithZeroTorqueAndUntouchedIntegral) {
  GainScheduledPid pid(two_point_table(), PidSettings{});
  Eigen::Vector3d u(1, 1, 1);
  ASSERT_EQ(pid.control(Eigen::Vector3d(0.1, 0, 0), Eigen::Vector3d::Zero(), 0, u), PidStatus::Ok);
  const Eigen::Vector3d before = pid.integral();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(pid.control(Eigen::Vector3d(nan, 0, 0), Eigen::Vector3d::Zero(), 0, u), PidStatus::NonFiniteInput);
  EXPECT_EQ(u, Eigen::Vector3d::Zero());
  EXPECT_EQ(pid.integral(), before);
  EXPECT_EQ(pid.control(Eigen::Vector3d::Zero(), Eigen::Vector3d(0, INFINITY, 0), 0, u), PidStatus::NonFiniteInput);
  EXPECT_EQ(pid.control(Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), nan, u), PidStatus::NonFiniteInput);
}

TEST(Pid, ControlDoesNotAllocate) {
  GainScheduledPid pid(two_point_table(), PidSettings{});
  Eigen::Vector3d u;
  const std::uint64_t before = thetad::test::malloc_count();
  for (int k = 0; k < 1000; ++k) {
    (void)pid.control(Eigen::Vector3d(0.01, -0.02, 0.03), Eigen::Vector3d(0.1, 0, 0), 0.1 * k, u);
  }
  EXPECT_EQ(thetad::test::malloc_count(), before);
}

TEST(Pid, ValueCountIsTenPerBreakpoint) {
  EXPECT_EQ(two_point_table().value_count(), 20u);
}

// Pole placement on the double integrator I e'' = u: with
// Kd = I(2 zeta wn + p), Kp = I(wn^2 + 2 zeta wn p), Ki = I wn^2 p the closed loop is
// (s + p)(s^2 + 2 zeta wn s + wn^2); a constant disturbance torque is rejected with
// zero steady-state error (integral action).
TEST(Pid, PolePlacementGainsRejectAConstantDisturbanceOnADoubleIntegrator) {
  const double I = 2.0e6, wn = 1.5, zeta = 0.8, p = wn / 3;
  PidGainTable t;
  t.breakpoints = {0.0};
  for (std::size_t a = 0; a < 3; ++a) {
    t.kp[a] = {I * (wn * wn + 2 * zeta * wn * p)};
    t.ki[a] = {I * wn * wn * p};
    t.kd[a] = {I * (2 * zeta * wn + p)};
  }
  PidSettings s;
  s.dt = 0.001;
  s.integrator_limit = 100.0;
  GainScheduledPid pid(t, s);
  Eigen::Vector3d e = Eigen::Vector3d::Zero(), w = Eigen::Vector3d::Zero(), u;
  const Eigen::Vector3d disturbance(1e5, -2e5, 5e4);
  double peak = 0;
  for (int k = 0; k < 40000; ++k) {  // 40 s
    ASSERT_EQ(pid.control(e, w, 0.0, u), PidStatus::Ok);
    const Eigen::Vector3d acc = (u + disturbance) / I;
    w += s.dt * acc;
    e += s.dt * w;
    peak = std::max(peak, e.cwiseAbs().maxCoeff());
  }
  // Not rounding tolerances: the disturbance moves the vehicle by O(d / (I wn^2)) ~ 4e-2
  // rad (clearly above 1e-3), and after 40 s the slowest closed-loop pole (p = 0.5/s) has
  // decayed by e^-20 ~ 2e-9, so the offset left is far below 1e-3 of the peak.
  EXPECT_GT(peak, 1e-3);                          // the disturbance did move the vehicle
  EXPECT_LT(e.cwiseAbs().maxCoeff(), 1e-3 * peak);  // and the integral removed the offset
}

TEST(Pid, ValidateRejectsBadTablesNamingTheField) {
  auto expect_throw = [](PidGainTable t, const char* what) {
    try {
      t.validate();
      ADD_FAILURE() << "no throw for " << what;
    } catch (const std::invalid_argument& e) {
      EXPECT_THAT(e.what(), HasSubstr(what));
    }
  };
  PidGainTable t = two_point_table();
  t.breakpoints.clear();
  expect_throw(t, "breakpoints must not be empty");
  t = two_point_table();
  t.breakpoints = {1.0, 1.0};
  expect_throw(t, "strictly increasing");
  t = two_point_table();
  t.breakpoints = {0.0, NAN};
  expect_throw(t, "breakpoints must be finite");
  t = two_point_table();
  t.kp[1].push_back(1.0);
  expect_throw(t, "kp[pitch]");
  t = two_point_table();
  t.ki[2][0] = -1.0;
  expect_throw(t, "ki[yaw]");
  t = two_point_table();
  t.kd[0][1] = INFINITY;
  expect_throw(t, "kd[roll]");
  EXPECT_THROW(GainScheduledPid(PidGainTable{}, PidSettings{}), std::invalid_argument);
}

TEST(Pid, ValidateRejectsBadSettingsNamingTheField) {
  PidSettings s;
  s.dt = 0.0;
  EXPECT_THAT([&] { s.validate(); }, ::testing::ThrowsMessage<std::invalid_argument>(HasSubstr("PidSettings.dt")));
  s = PidSettings{};
  s.integrator_limit = -1.0;
  EXPECT_THAT([&] { s.validate(); },
              ::testing::ThrowsMessage<std::invalid_argument>(HasSubstr("PidSettings.integrator_limit")));
  EXPECT_THROW(GainScheduledPid(two_point_table(), s), std::invalid_argument);
  EXPECT_NO_THROW(PidSettings{}.validate());
}

}  // namespace
