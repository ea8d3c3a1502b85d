// Control allocator and actuators of the synthetic X-33-class vehicle.
#include "thetad/verify/effectors.hpp"

#include <gtest/gtest.h>

#include "tolerance.hpp"

#include <cmath>
#include <iostream>
#include <numbers>
#include <random>

namespace {

using namespace thetad::verify;
constexpr double kDeg = std::numbers::pi / 180.0;
namespace tol = thetad::test::tol;

// Bound on ||B d - tau|| for an allocation d (effectors.cpp, allocate): the last pass
// solves (M + f I) lambda = r, M = B W_free B^T over the free effectors (those strictly
// inside their travel), r = tau - sum over the frozen ones of B_j d_j, f = 1e-10 tr(M)
// (the allocator's Tikhonov floor, a model constant of effectors.cpp). Exactly,
// B d - tau = -f lambda, so ||B d - tau|| <= f ||M^-1|| ||r||; the rounding adds
// k eps kappa(M) ||r|| (products over 12 effectors to form M, a 3x3 LDLT, 12-term
// B W^T lambda and the test's own B d: k = 12 + 9 + 12 + 12 = 45) and the 12-term
// frozen-column sums (k = 12 on | |B||d| |).
double allocation_residual_bound(const EffectivenessMatrix& B, const EffectorVector& w, const EffectorVector& d,
                                 const EffectorVector& lo, const EffectorVector& hi, const Eigen::Vector3d& tau) {
  EffectorVector wf = w;
  Eigen::Vector3d r = tau;
  for (int j = 0; j < kNumEffectors; ++j)
    if (!(d[j] > lo[j] && d[j] < hi[j])) {
      wf[j] = 0.0;
      r -= B.col(j) * d[j];
    }
  const Eigen::Matrix3d M = B * wf.asDiagonal() * B.transpose();
  const Eigen::Vector3d sv = Eigen::JacobiSVD<Eigen::Matrix3d>(M).singularValues();
  const double f = 1e-10 * std::max(M.trace(), 1e-300);
  const double floor_part = sv(2) > 0.0 ? f / (sv(2) + f) * r.norm() : r.norm();
  const double kappa = sv(2) > 0.0 ? sv(0) / sv(2) : 1.0 / tol::kEps;
  return floor_part + tol::bound(45, kappa * r.norm()) +
         tol::bound(12, (B.cwiseAbs() * d.cwiseAbs()).norm());
}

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
  const double bound = allocation_residual_bound(B, w, d, lo, hi, tau);
  EXPECT_LE((B * d - tau).norm(), bound);
  EXPECT_LE((r.achieved - tau).norm(), bound);
  std::cout << "allocation residual / bound = " << tol::fmt((B * d - tau).norm() / bound) << "\n";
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
    // the SVD's null space is exact to ~ 12 eps ||B|| (backward stable), times ||n||
    ASSERT_LE((B * n).norm(), tol::bound(10 * 12, B.norm() * n.norm()));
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
  EXPECT_EQ(std::abs(d2[jmax]), hi2[jmax]);  // frozen at its bound: assigned exactly
  EXPECT_LE((B * d2 - tau).norm(), allocation_residual_bound(B, w, d2, lo2, hi2, tau));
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
    // up to the rounding of the two residuals (12-term products, k = 2 x 12)
    const double slack = tol::bound(24, (B.cwiseAbs() * clipped.cwiseAbs()).norm() +
                                            (B.cwiseAbs() * d.cwiseAbs()).norm() + tau.norm());
    EXPECT_LE((r.achieved - tau).norm(), (B * clipped - tau).norm() + slack);
  }
}

TEST_F(Allocator, ZeroDynamicPressureLeavesEnginesAloneAndFinite) {
  const EffectivenessMatrix B0 = effectiveness(v, 0.0, 0.25 * 1.8e6, EffectorVector::Ones());
  const Eigen::Vector3d tau(2e4, 1e5, -3e4);
  EffectorVector d;
  const auto r = allocate(B0, tau, lo, hi, w, d);
  EXPECT_TRUE(d.allFinite());
  EXPECT_LE((r.achieved - tau).norm(), allocation_residual_bound(B0, w, d, lo, hi, tau));
  // surfaces do nothing at qbar = 0: their columns of B0 are exact zeros, so are their
  // entries of W B0^T lambda
  ASSERT_EQ(B0.leftCols<kNumAeroSurfaces>().cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ(d.head<kNumAeroSurfaces>().cwiseAbs().maxCoeff(), 0.0);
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
  // truth - predicted = (B d - tau) + B (position - d - e_j (lock - d_j)); the free
  // actuators have settled (lag factor exp(-0.005/0.04) per step, 2000 steps: e^-250),
  // so: the allocation residual plus the rounding of the two 12-term products.
  const double bound = allocation_residual_bound(B, w, d, lo, hi, tau) +
                       tol::bound(24, (B.cwiseAbs() * act.position.cwiseAbs()).norm() + tau.norm());
  EXPECT_LE((truth - predicted).norm(), bound);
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
  // exact lag: p_k = c + (p_{k-1} - c) e^{-h/T}, 10 steps: 0.1 (1 - e^{-1}) up to 3 roundings
  // of size <= 0.1 per step and the rounded decay raised to the 10th (10 u): k = 20
  EXPECT_NEAR(act.position[0], 0.1 * (1 - std::exp(-1.0)), tol::bound(20, 0.1));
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
  // 100 slews of rate h = 0.0025 (each rounded, u) summed to <= 0.25 (u per addition):
  // 200 u on 0.25 -> k = 100
  EXPECT_NEAR(act.position[3], 0.25, tol::bound(100, 0.25));
  EffectorVector over = EffectorVector::Constant(5.0);
  ActuatorBank b = act;
  EXPECT_TRUE(b.step(over, 0.005));  // a command beyond travel is a position limit
}

}  // namespace
