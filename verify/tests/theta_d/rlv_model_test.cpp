// Unit tests of the paper's RLV attitude SDC model (core/include/thetad/rlv_model.hpp):
// Eqs. (21)-(29) against independent physics, the scheduled-G input map, the theta = 90
// deg guard, the error-rotation angles, and the online law's detail::all_finite check.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"  // GCC 12 false positive in Eigen rcond (CareSolver<9>)
#pragma GCC diagnostic ignored "-Wrestrict"  // GCC 12 false positive on "literal" + std::string at -O3
#endif
#include <gtest/gtest.h>

#include <Eigen/Dense>

#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <stdexcept>

#include "thetad/rlv_model.hpp"
#include "tolerance.hpp"
#include "thetad/theta_d.hpp"

namespace {

using thetad::ControlStatus;
using thetad::RlvAttitudeModel;
constexpr double kDeg = std::numbers::pi / 180.0;
namespace tol = thetad::test::tol;

Eigen::Matrix3d inertia() {
  Eigen::Matrix3d I;
  I << 1.2e6, 0.0, -6.0e4, 0.0, 4.8e6, 0.0, -6.0e4, 0.0, 5.3e6;
  return I;
}

TEST(RlvModel, FReproducesEulersEquationsAndThe321Kinematics) {
  RlvAttitudeModel m(thetad::RlvDesignParameters{}.g_omega);
  m.set_inertia(inertia());
  const Eigen::Vector3d gamma(0.3, 0.6, -0.4), w(0.02, -0.05, 0.03);
  m.set_sensed_attitude(gamma);
  const auto x = thetad::rlv_state(Eigen::Vector3d(0.1, 0.2, 0.3), w, Eigen::Vector3d(0.01, -0.02, 0.03));
  RlvAttitudeModel::StateMatrix F;
  m.F(x, 0.0, F);
  const RlvAttitudeModel::StateVector f = F * x;
  // d/dt int e = e
  // F(0:3, :) x = 0 ... 0 + 1 e: exact products, one rounding at most (k = 1)
  EXPECT_LE((f.head<3>() - x.tail<3>()).norm(), tol::bound(1, x.tail<3>().norm()));
  // Euler's equation with tau = 0: I w' = -w x (I w)   (Eq. 21)
  const Eigen::Vector3d wdot = -inertia().inverse() * w.cross(inertia() * w);
  // Both sides are three chained 3x3 products (-I^-1 Omega I x vs -I^-1 (w x I w)), with
  // cancellation in the cross product, so the scale is the magnitude | |I^-1||Omega||I||w| |:
  // each side <= 3 products of 3 terms (+ the zero columns of F x, exact): 9 u per side,
  // 18 u = 9 eps in all -> k = 9.
  Eigen::Matrix3d Om;
  Om << 0.0, -w(2), w(1), w(2), 0.0, -w(0), -w(1), w(0), 0.0;
  const double mag = (inertia().inverse().cwiseAbs() * Om.cwiseAbs() * inertia().cwiseAbs() * w.cwiseAbs()).norm();
  EXPECT_LE((f.segment<3>(3) - wdot).norm(), tol::bound(9, mag));
  // S(gamma) w equals the 3-2-1 Euler-angle rates: propagate the attitude quaternion by
  // q' = q (x) [0, w/2] over a short step and differentiate the extracted angles.
  const double h = 1e-6;
  const Eigen::Quaterniond q = thetad::euler321_to_quaternion(gamma);
  auto advance = [&](double dt) {
    const Eigen::Quaterniond dq(Eigen::AngleAxisd(w.norm() * dt, w.normalized()));
    return thetad::quaternion_to_euler321(q * dq);
  };
  const Eigen::Vector3d rates = (advance(h) - advance(-h)) / (2 * h);
  // Central difference: rounding of the two extracted angle triples (|angle| <= pi; the
  // quaternion product, the angle-axis quaternion and the atan2/asin extraction: <= 10
  // roundings of pi per angle, 20 for a difference, sqrt 3 for the 3-vector norm), divided
  // by 2h, plus the truncation h^2 / 6 times the third time derivative of the angles,
  // O(||w||^3) with the derivatives of S(gamma) at theta = 0.6 rad below 10: 10 ||w||^3.
  const double fd_bound = tol::bound(20.0 * std::sqrt(3.0), std::numbers::pi / (2 * h)) +
                          h * h / 6.0 * 10.0 * std::pow(w.norm(), 3);
  EXPECT_LE((f.tail<3>() - rates).norm(), fd_bound);
  // B = [0; I^-1; 0]
  RlvAttitudeModel::InputMatrix B;
  m.B(x, 0.0, B);
  // the model stores inertia.inverse(), the same closed-form cofactor inverse of the same
  // matrix: equal up to the compiler's contraction of its products (k = 2)
  EXPECT_LE((B.middleRows<3>(3) - inertia().inverse()).norm(), tol::bound(2, inertia().inverse().norm()));
  EXPECT_EQ(B.topRows<3>().norm() + B.bottomRows<3>().norm(), 0.0);
}

TEST(RlvModel, ScheduledRMakesBRinvBTransposeTheConstantG) {
  const thetad::RlvDesignParameters p;
  RlvAttitudeModel m(p.g_omega);
  m.set_inertia(inertia());
  RlvAttitudeModel::InputMatrix B;
  m.B(RlvAttitudeModel::StateVector::Zero(), 0.0, B);
  const Eigen::Matrix3d Rinv = inertia() * p.g_omega * inertia();  // R^-1 = I G_w I
  RlvAttitudeModel::StateMatrix G;
  m.G(G);
  // B R^-1 B^T = I^-1 (I G_w I) I^-1: four 3-term products (12 u) plus the inverse's own
  // relative error (<= ~2 cond(I) u per entry, cofactor formula), on the magnitude
  // | |I^-1||I||G_w||I||I^-1| |: k = 6 + cond(I) (Frobenius condition number).
  const Eigen::Matrix3d Iinv = inertia().inverse();
  const double condI = inertia().norm() * Iinv.norm();
  const double magG = (Iinv.cwiseAbs() * inertia().cwiseAbs() * p.g_omega.cwiseAbs() * inertia().cwiseAbs() *
                       Iinv.cwiseAbs()).norm();
  EXPECT_LE((B * Rinv * B.transpose() - G).norm(), tol::bound(6 + condI, magG));
  // u = -R^-1 B^T lambda
  RlvAttitudeModel::StateVector lambda;
  lambda << 1, 2, 3, 4, 5, 6, 7, 8, 9;
  Eigen::Vector3d u;
  m.input_from_costate(lambda, 0.0, lambda, u);
  const Eigen::Vector3d expect = -Rinv * B.transpose() * lambda;
  // -I G_w lambda_w (2 products) vs -(I G_w I) I^-1 lambda_w (3 products + I^-1 I ~ 1):
  // 3 terms each, 15 u, plus the inverse (cond(I) u): k = 8 + cond(I) on the magnitude.
  const double magu = (inertia().cwiseAbs() * p.g_omega.cwiseAbs() * inertia().cwiseAbs() * Iinv.cwiseAbs() *
                       lambda.segment<3>(3).cwiseAbs()).norm();
  EXPECT_LE((u - expect).norm(), tol::bound(8 + condI, magu));
}

TEST(RlvModel, PitchGuardBoundsTheEulerRateMatrixAtNinetyDegrees) {
  const double guard = 88.0 * kDeg;
  for (double phi : {0.0, 0.4, -1.2}) {
    const Eigen::Matrix3d S90 = RlvAttitudeModel::euler_rate_matrix(Eigen::Vector3d(phi, 90.0 * kDeg, 0.0), guard);
    const Eigen::Matrix3d Sg = RlvAttitudeModel::euler_rate_matrix(Eigen::Vector3d(phi, guard, 0.0), guard);
    ASSERT_TRUE(S90.allFinite());
    // the largest entry, tan(theta) cos(phi) or cos(phi) / cos(theta) with |cos| clipped to
    // cos(guard): <= 1 / cos(guard) up to 2 roundings (quotient, product)
    EXPECT_LE(S90.cwiseAbs().maxCoeff(), 1.0 / std::cos(guard) + tol::bound(2, 1.0 / std::cos(guard)));
    // beyond the guard only sin(theta) still varies: S(90) is S(guard) with tan scaled by
    // 1/sin(guard). cos(guard) is not clipped at the guard itself, so (2,2) is the same
    // quotient (bitwise); (0,2) = (sin/c) cos(phi) vs (1/c) cos(phi): 3 + 1 roundings.
    EXPECT_EQ(S90(2, 2), Sg(2, 2));
    EXPECT_NEAR(S90(0, 2), Sg(0, 2) / std::sin(guard), tol::bound(4, std::abs(S90(0, 2))));
  }
  // exact below the guard: Eq. (24)
  const Eigen::Vector3d g(0.3, 70.0 * kDeg, 0.1);
  const Eigen::Matrix3d S = RlvAttitudeModel::euler_rate_matrix(g, guard);
  EXPECT_DOUBLE_EQ(S(0, 1), std::tan(g(1)) * std::sin(g(0)));
  EXPECT_DOUBLE_EQ(S(2, 2), std::cos(g(0)) / std::cos(g(1)));
  // symmetric for theta < -guard
  const Eigen::Matrix3d Sm = RlvAttitudeModel::euler_rate_matrix(Eigen::Vector3d(0.0, -90.0 * kDeg, 0.0), guard);
  EXPECT_NEAR(Sm(2, 2), 1.0 / std::cos(guard), tol::bound(2, 1.0 / std::cos(guard)));  // cos(0) / c: one quotient
  EXPECT_LT(Sm(0, 2), 0.0);
}

TEST(RlvModel, LaunchAtExactlyNinetyDegreesGivesFiniteBoundedTorques) {
  const thetad::RlvDesignParameters p;  // paper design: K = 2, k = 1, a = 0.01, guard 88 deg
  thetad::ThetaDController<RlvAttitudeModel> td(thetad::make_rlv_model(p), thetad::make_rlv_design(p));
  auto lqr_params = p;
  lqr_params.terms = 0;
  lqr_params.k.clear();
  lqr_params.a.clear();
  thetad::ThetaDController<RlvAttitudeModel> lqr(thetad::make_rlv_model(lqr_params), thetad::make_rlv_design(lqr_params));
  // a launch-like state: small attitude errors (wind-up of roll/yaw at lock), small rates
  const auto x = thetad::rlv_state(Eigen::Vector3d(0.0, 0.0, 0.0), Eigen::Vector3d(0.002, -0.001, 0.003),
                                   Eigen::Vector3d(0.01, -0.005, 0.02));
  double worst_ratio = 0.0;
  for (double t : {0.0, 1.0, 10.0, 50.0, 200.0, 1e4}) {
    Eigen::Vector3d u90, ug, ul;
    for (auto* c : {&td, &lqr}) {
      c->model().set_inertia(inertia());
      c->model().set_sensed_attitude(Eigen::Vector3d(0.0, 90.0 * kDeg, 0.0));
    }
    ASSERT_EQ(td.control(x, t, u90), ControlStatus::Ok) << "t = " << t;
    ASSERT_EQ(lqr.control(x, t, ul), ControlStatus::Ok);
    ASSERT_TRUE(u90.allFinite());
    worst_ratio = std::max(worst_ratio, u90.norm() / ul.norm());
    // the guard is continuous: slightly above the guard the torque hardly differs from 90 deg
    td.model().set_sensed_attitude(Eigen::Vector3d(0.0, 88.001 * kDeg, 0.0));
    ASSERT_EQ(td.control(x, t, ug), ControlStatus::Ok);
    EXPECT_LE((u90 - ug).norm(), 1e-3 * ug.norm()) << "t = " << t;
  }
  // bounded: within a small factor of the fixed-gain (T0) torque for any t, including eps = 1
  EXPECT_LE(worst_ratio, 5.0);
  RecordProperty("worst_torque_ratio_to_lqr", std::to_string(worst_ratio));
}

TEST(RlvErrorAngles, EqualTheEulerDifferenceNearLevelAttitude) {
  const Eigen::Vector3d c(0.01, -0.02, 0.015), d(1e-3, -2e-3, 1.5e-3);
  const Eigen::Vector3d e = thetad::rlv_error_angles(c + d, c);
  EXPECT_LE((e - d).norm(), 0.05 * d.norm());  // S(gamma) ~ I within 2%
}

TEST(RlvErrorAngles, ToFirstOrderEqualInverseEulerRateMatrixTimesDifference) {
  const Eigen::Vector3d c(0.3, 60.0 * kDeg, -0.5), dir(0.4, -0.3, 0.8);
  const Eigen::Matrix3d Sinv = RlvAttitudeModel::euler_rate_matrix(c, 89.0 * kDeg).inverse();
  double prev = 0.0;
  for (double h : {1e-2, 1e-3, 1e-4}) {
    const Eigen::Vector3d e = thetad::rlv_error_angles(c + h * dir, c);
    const double err = (e - Sinv * (h * dir)).norm();
    EXPECT_LE(err, 2.0 * h * h) << "h = " << h;  // O(h^2) remainder
    if (prev > 0.0) {
      EXPECT_LT(err, 0.02 * prev);
    }
    prev = err;
  }
}

TEST(RlvErrorAngles, VanishAcrossGimbalLockWhereEulerDifferencesJump) {
  // At theta = 90 deg the 3-2-1 rotation depends on phi - psi only: these two attitudes
  // are the same rotation although their Euler angles differ by 30 deg in roll and yaw.
  const Eigen::Vector3d s(30.0 * kDeg, 90.0 * kDeg, 0.0), c(0.0, 90.0 * kDeg, -30.0 * kDeg);
  EXPECT_LE(thetad::rlv_error_angles(s, c).norm(), 1e-7);
  // and a small genuine rotation near lock gives a small error
  const Eigen::Vector3d s2(30.0 * kDeg, 89.5 * kDeg, 0.0);
  EXPECT_LE(thetad::rlv_error_angles(s2, c).norm(), 1.0 * kDeg);
}

TEST(RlvErrorAngles, AreWrappedToMinusPiPi) {
  const Eigen::Vector3d e = thetad::rlv_error_angles(Eigen::Vector3d(0, 0, 179.0 * kDeg), Eigen::Vector3d(0, 0, -179.0 * kDeg));
  // angles of size <= pi, a few operations (difference, wrap, rotation round trip): the
  // round trip through the rotation costs ~10 roundings of pi -> k = 10
  EXPECT_NEAR(e(2), -2.0 * kDeg, tol::bound(10, std::numbers::pi));
  const Eigen::Vector3d f = thetad::rlv_error_angles(Eigen::Vector3d(std::numbers::pi, 0, 0), Eigen::Vector3d::Zero());
  EXPECT_NEAR(std::abs(f(0)), std::numbers::pi, tol::bound(10, std::numbers::pi));  // as above
  EXPECT_GT(f(0), 0.0);  // -pi excluded
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-4.0, 4.0);
  for (int i = 0; i < 100; ++i) {
    const Eigen::Vector3d a = thetad::rlv_error_angles(Eigen::Vector3d(u(rng), u(rng) / 3, u(rng)),
                                                       Eigen::Vector3d(u(rng), u(rng) / 3, u(rng)));
    EXPECT_TRUE((a.array() > -std::numbers::pi).all() && (a.array() <= std::numbers::pi).all());
  }
}

// detail::all_finite (the online law's branch-free finiteness check, sum of x * 0) against
// Eigen's allFinite on every position of NaN, +inf, -inf, and on finite extremes.
TEST(ThetaDDetail, AllFiniteAgreesWithAllFiniteForEveryEntryAndKindOfNonFinite) {
  using L = std::numeric_limits<double>;
  Eigen::Matrix<double, 9, 9> m = Eigen::Matrix<double, 9, 9>::Constant(1.0);
  m(0, 0) = L::max();
  m(1, 1) = -L::max();
  m(2, 2) = L::denorm_min();
  m(3, 3) = -0.0;
  ASSERT_TRUE(m.allFinite());
  EXPECT_TRUE(thetad::detail::all_finite(m));
  for (double bad : {L::quiet_NaN(), L::infinity(), -L::infinity()}) {
    for (Eigen::Index k = 0; k < m.size(); ++k) {
      Eigen::Matrix<double, 9, 9> b = m;
      b.data()[k] = bad;
      ASSERT_FALSE(b.allFinite());
      EXPECT_FALSE(thetad::detail::all_finite(b)) << "entry " << k << " = " << bad;
    }
  }
  Eigen::VectorXd v = Eigen::VectorXd::Zero(45);
  EXPECT_TRUE(thetad::detail::all_finite(v));
  v(44) = -L::infinity();
  EXPECT_FALSE(thetad::detail::all_finite(v));
  EXPECT_TRUE(thetad::detail::all_finite(Eigen::VectorXd()));  // empty: vacuously finite, as allFinite
  EXPECT_TRUE(Eigen::VectorXd().allFinite());
}

TEST(RlvModel, RejectsBadParameters) {
  Eigen::Matrix3d bad = thetad::RlvDesignParameters{}.g_omega;
  bad(0, 2) = 1.0;  // not symmetric
  EXPECT_THROW(RlvAttitudeModel m(bad), std::invalid_argument);
  EXPECT_THROW(RlvAttitudeModel m(-Eigen::Matrix3d::Identity()), std::invalid_argument);
  EXPECT_THROW(RlvAttitudeModel m(Eigen::Matrix3d::Identity(), 91.0 * kDeg), std::invalid_argument);
  thetad::RlvDesignParameters p;
  p.attitude0(1) = 89.0 * kDeg;  // beyond the 88 deg guard
  EXPECT_THROW(p.validate(), std::invalid_argument);
  p = {};
  p.q_diag(3) = -1.0;
  EXPECT_THROW(p.validate(), std::invalid_argument);
  p = {};
  p.k = {1.0};
  EXPECT_THROW(p.validate(), std::invalid_argument);
  p = {};
  p.a = {0.01, -0.01};
  EXPECT_THROW(p.validate(), std::invalid_argument);
  p = {};
  p.t0_refinement_steps = -1;
  EXPECT_THROW(p.validate(), std::invalid_argument);
  p = {};
  p.attitude0(0) = std::nan("");
  EXPECT_THROW(p.validate(), std::invalid_argument);
}

}  // namespace
