// Control allocator and actuators of the synthetic X-33-class vehicle.
#include "thetad/verify/effectors.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

namespace {

using namespace thetad::verify;
constexpr double kDeg = std::numbers::pi / 180.0;

struct Allocator : ::testing::Test {
  Vehicle v = load_vehicle();
  EffectorVector lo, hi, w;
  EffectivenessMatrix B;
  void SetUp() override {
    for (int j = 0; j < kNumEffectors; ++j) {
      const auto& e = v.effectors[static_cast<std::size_t>(j)];
      lo[j] = e.min;
      hi[j] = e.max;
      w[j] = std::pow(0.5 * (e.max - e.min), 2);
    }
    B = effectiveness(v, 20e3, 0.25 * 2.0e6, EffectorVector::Ones());  // near max-q, full thrust
  }
  double weighted_norm(const EffectorVector& d) const { return (d.array().square() / w.array()).sum(); }
};

TEST_F(Allocator, AchievedEqualsCommandedWhenUnsaturated) {
  const Eigen::Vector3d tau(1e5, -2e5, 5e4);
  EffectorVector d;
  const auto r = allocate(B, tau, lo, hi, w, d);
  EXPECT_EQ(r.passes, 1);
  EXPECT_EQ(r.saturated, 0);
  EXPECT_LT((B * d - tau).norm(), 1e-9 * tau.norm());
  EXPECT_LT((r.achieved - tau).norm(), 1e-9 * tau.norm());
}

TEST_F(Allocator, UnsaturatedSolutionHasMinimumWeightedNorm) {
  const Eigen::Vector3d tau(-3e4, 1.5e5, -8e4);
  EffectorVector d;
  (void)allocate(B, tau, lo, hi, w, d);
  // any null-space perturbation (B n = 0) increases sum d_j^2 / w_j
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(Eigen::MatrixXd(B), Eigen::ComputeFullV);
  const Eigen::MatrixXd N = svd.matrixV().rightCols(kNumEffectors - 3);
  std::mt19937_64 g(7);
  std::uniform_real_distribution<double> U(-1, 1);
  for (int k = 0; k < 20; ++k) {
    Eigen::VectorXd c(N.cols());
    for (Eigen::Index i = 0; i < c.size(); ++i) c[i] = U(g);
    const EffectorVector n = 1e-3 * N * c;
    ASSERT_LT((B * n).norm(), 1e-6);
    EXPECT_GT(weighted_norm(d + n), weighted_norm(d));
  }
}

TEST_F(Allocator, RedistributionRecoversTheTorqueWhenOneEffectorSaturates) {
  const Eigen::Vector3d tau(0, 4e5, 0);
  EffectorVector d;
  (void)allocate(B, tau, lo, hi, w, d);
  // tighten the bound of the most used effector below its unconstrained value
  Eigen::Index jmax;
  (d.array().abs() / (hi - lo).array()).maxCoeff(&jmax);
  EffectorVector lo2 = lo, hi2 = hi;
  hi2[jmax] = std::min(hi[jmax], 0.5 * std::abs(d[jmax]));
  lo2[jmax] = -hi2[jmax];
  EffectorVector d2;
  const auto r = allocate(B, tau, lo2, hi2, w, d2);
  EXPECT_GE(r.passes, 2);
  EXPECT_NEAR(std::abs(d2[jmax]), hi2[jmax], 1e-15);
  EXPECT_LT((B * d2 - tau).norm(), 1e-8 * tau.norm());
}

TEST_F(Allocator, DegradesGracefullyWhenTheDemandExceedsAuthority) {
  for (const Eigen::Vector3d& tau : {Eigen::Vector3d(5e7, 0, 0), Eigen::Vector3d(0, -5e7, 0),
                                    Eigen::Vector3d(1e7, 3e7, -2e7)}) {
    EffectorVector d;
    const auto r = allocate(B, tau, lo, hi, w, d);
    EXPECT_TRUE(d.allFinite());
    EXPECT_TRUE(((d.array() >= lo.array()) && (d.array() <= hi.array())).all());
    EXPECT_GT(r.saturated, 0);
    // the achieved torque still points the right way, and redistribution does at
    // least as well as clipping the unconstrained pseudo-inverse
    EXPECT_GT(r.achieved.dot(tau), 0.0);
    EffectorVector big_lo = EffectorVector::Constant(-1e9), big_hi = EffectorVector::Constant(1e9), d_unc;
    (void)allocate(B, tau, big_lo, big_hi, w, d_unc);
    const EffectorVector clipped = d_unc.cwiseMax(lo).cwiseMin(hi);
    EXPECT_LE((r.achieved - tau).norm(), (B * clipped - tau).norm() * (1 + 1e-12));
  }
}

TEST_F(Allocator, ZeroDynamicPressureLeavesEnginesAloneAndFinite) {
  const EffectivenessMatrix B0 = effectiveness(v, 0.0, 0.25 * 1.8e6, EffectorVector::Ones());
  const Eigen::Vector3d tau(2e4, 1e5, -3e4);
  EffectorVector d;
  const auto r = allocate(B0, tau, lo, hi, w, d);
  EXPECT_TRUE(d.allFinite());
  EXPECT_LT((r.achieved - tau).norm(), 1e-8 * tau.norm());
  EXPECT_LT(d.head<kNumAeroSurfaces>().cwiseAbs().maxCoeff(), 1e-9);  // surfaces do nothing at qbar = 0
}

TEST_F(Allocator, LockedSurfaceIsUnknownToTheAllocator) {
  // The allocator is given only effectiveness and travel: it keeps commanding the
  // right inboard elevon; the truth torque misses by that column times the lock error.
  const int j = static_cast<int>(Effector::RightInboardElevon);
  const Eigen::Vector3d tau(0, -1e5, 0);
  EffectorVector d;
  (void)allocate(B, tau, lo, hi, w, d);
  ActuatorBank act;
  act.lo = lo;
  act.hi = hi;
  act.rate = EffectorVector::Constant(10.0);
  act.lag = EffectorVector::Constant(0.04);
  act.locked[j] = true;
  act.lock_position[j] = 10 * kDeg;
  for (int k = 0; k < 2000; ++k) (void)act.step(d, 0.005);  // 10 s: settled
  EXPECT_DOUBLE_EQ(act.position[j], 10 * kDeg);
  EXPECT_GT(std::abs(d[j] - 10 * kDeg), 1 * kDeg);  // the command is not the lock angle
  const Eigen::Vector3d truth = B * act.position;
  const Eigen::Vector3d predicted = tau + B.col(j) * (10 * kDeg - d[j]);
  EXPECT_LT((truth - predicted).norm(), 1e-6 * tau.norm());
  EXPECT_GT((truth - tau).norm(), 0.05 * tau.norm());
}

TEST(Actuators, FirstOrderLagReaches63PercentInOneTimeConstant) {
  ActuatorBank act;
  act.lo = EffectorVector::Constant(-1);
  act.hi = EffectorVector::Constant(1);
  act.rate = EffectorVector::Constant(100);
  act.lag = EffectorVector::Constant(0.05);
  const EffectorVector cmd = EffectorVector::Constant(0.1);
  for (int k = 0; k < 10; ++k) (void)act.step(cmd, 0.005);
  EXPECT_NEAR(act.position[0], 0.1 * (1 - std::exp(-1.0)), 1e-12);
}

TEST(Actuators, RateLimitBoundsTheSlewAndIsReported) {
  ActuatorBank act;
  act.lo = EffectorVector::Constant(-1);
  act.hi = EffectorVector::Constant(1);
  act.rate = EffectorVector::Constant(0.5);
  act.lag = EffectorVector::Constant(0.01);
  const EffectorVector cmd = EffectorVector::Constant(0.8);
  bool limited = false;
  for (int k = 0; k < 100; ++k) limited |= act.step(cmd, 0.005);  // 0.5 s at 0.5 /s
  EXPECT_TRUE(limited);
  EXPECT_NEAR(act.position[3], 0.25, 1e-12);
  EffectorVector over = EffectorVector::Constant(5.0);
  ActuatorBank b = act;
  EXPECT_TRUE(b.step(over, 0.005));  // a command beyond travel is a position limit
}

}  // namespace
