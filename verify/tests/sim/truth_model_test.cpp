// Truth model: conservation laws, RK4 order, quaternion norm, Eq. (23) kinematics.
#include "thetad/verify/truth_model.hpp"

#include <gtest/gtest.h>

#include "tolerance.hpp"

#include <cmath>
#include <numbers>

namespace {

using namespace thetad::verify;
constexpr double kDeg = std::numbers::pi / 180.0;
namespace tol = thetad::test::tol;

// Secular drift of a conserved quantity over `steps` RK4 steps of size h (relative):
// per step the truncation C (w h)^5 (RK4 local error: the fifth time derivative / 120;
// for Euler's equations it scales as ||w||^5 times inertia-ratio factors <= 3^4 = 81, so
// C = 1 covers it) plus ~20 roundings (the four stages' 3x3 products and the update),
// added up linearly (worst case, no cancellation).
double rk4_drift_bound(double w, double h, long steps) {
  return static_cast<double>(steps) * (std::pow(w * h, 5) + tol::bound(20, 1.0));
}

Eigen::Matrix3d vehicle_like_inertia() {
  Eigen::Matrix3d I;
  I << 1.6e6, 0, -1.0e5, 0, 4.0e6, 0, -1.0e5, 0, 4.6e6;
  return I;
}

Eigen::Vector3d inertial_momentum(const RigidBodyState& s, const Eigen::Matrix3d& I) { return s.q * (I * s.omega); }

RigidBodyState integrate_free(const Eigen::Vector3d& w0, double h, double T) {
  RigidBodyState s;
  s.q = quaternion_from_euler_321(Eigen::Vector3d(0.1, 0.7, -0.3));
  s.omega = w0;
  const auto in = InertiaSamples::constant(vehicle_like_inertia());
  const int n = static_cast<int>(std::lround(T / h));
  for (int k = 0; k < n; ++k) rk4_step(s, Eigen::Vector3d::Zero(), in, h);
  return s;
}

TEST(TruthModel, TorqueFreeBodyConservesAngularMomentumAndEnergy) {
  const Eigen::Matrix3d I = vehicle_like_inertia();
  RigidBodyState s;
  s.q = quaternion_from_euler_321(Eigen::Vector3d(0.1, 0.7, -0.3));
  s.omega = Eigen::Vector3d(0.2, 0.05, 0.1);  // tumbling close to the intermediate axis
  const Eigen::Vector3d H0 = inertial_momentum(s, I);
  const double E0 = 0.5 * s.omega.dot(I * s.omega);
  const auto in = InertiaSamples::constant(I);
  double worst_h = 0, worst_e = 0;
  for (int k = 0; k < 200 * 200; ++k) {  // 200 s at 200 Hz
    rk4_step(s, Eigen::Vector3d::Zero(), in, 1.0 / 200);
    worst_h = std::max(worst_h, (inertial_momentum(s, I) - H0).norm() / H0.norm());
    worst_e = std::max(worst_e, std::abs(0.5 * s.omega.dot(I * s.omega) - E0) / E0);
  }
  // RK4 local error ~ (w h)^5 ~ 2e-15 per step plus rounding: rk4_drift_bound (~3e-10 here).
  const double bound = rk4_drift_bound(Eigen::Vector3d(0.2, 0.05, 0.1).norm(), 1.0 / 200, 200 * 200);
  EXPECT_LE(worst_h, bound);
  EXPECT_LE(worst_e, bound);
}

TEST(TruthModel, Rk4GlobalErrorConvergesAtFourthOrder) {
  const Eigen::Vector3d w0(0.8, 0.3, -0.5);
  const double T = 20.0;
  const RigidBodyState ref = integrate_free(w0, 1.0 / 1600, T);
  auto err = [&](double h) {
    const RigidBodyState s = integrate_free(w0, h, T);
    return (s.omega - ref.omega).norm() + s.q.angularDistance(ref.q);
  };
  const double e1 = err(1.0 / 25), e2 = err(1.0 / 50), e3 = err(1.0 / 100);
  const double order12 = std::log2(e1 / e2), order23 = std::log2(e2 / e3);
  // Not rounding tolerances: the fitted order of a fourth-order method is 4 up to the next
  // term of the error expansion (+-0.3 at these h); the smallest error (h = 1/100, 2e-10)
  // must stay 10x above the worst-case rounding floor (rk4_drift_bound without the
  // truncation: 2000 steps x 20 eps = 9e-12), else the fitted order would measure rounding.
  ASSERT_GT(e3, 10.0 * static_cast<double>(T * 100) * tol::bound(20, 1.0));
  EXPECT_NEAR(order12, 4.0, 0.3) << e1 << " " << e2;
  EXPECT_NEAR(order23, 4.0, 0.3) << e2 << " " << e3;
}

TEST(TruthModel, QuaternionStaysUnitUnderTorque) {
  RigidBodyState s;
  const auto in = InertiaSamples::constant(vehicle_like_inertia());
  double worst = 0;
  for (int k = 0; k < 40000; ++k) {
    const double t = k / 200.0;
    rk4_step(s, Eigen::Vector3d(1e5 * std::sin(t), 2e5 * std::cos(0.3 * t), -5e4), in, 1.0 / 200);
    worst = std::max(worst, std::abs(s.q.norm() - 1.0));
  }
  // q is normalized every step (sqrt of 4 squares, 4 quotients: ~4 u) and this test's
  // norm adds ~3 u: k = 4 (eps = 2u)
  EXPECT_LE(worst, tol::bound(4, 1.0));
}

// With I(t) varying and no torque, d(I w)/dt = -w x (I w): the inertial angular
// momentum is still conserved -- only if the I-dot w term is kept.
TEST(TruthModel, TimeVaryingInertiaKeepsInertialMomentumOnlyWithIdotTerm) {
  const Eigen::Matrix3d I0 = vehicle_like_inertia();
  const Eigen::Matrix3d Idot = -0.004 * I0;  // loses 0.4 %/s, like a propellant burn
  const double h = 1.0 / 200;
  RigidBodyState s;
  s.omega = Eigen::Vector3d(0.05, 0.02, -0.03);
  const Eigen::Vector3d H0 = inertial_momentum(s, I0);
  RigidBodyState wrong = s;
  for (int k = 0; k < 200 * 100; ++k) {
    const double t = k * h;
    InertiaSamples in{I0 + t * Idot, I0 + (t + h / 2) * Idot, I0 + (t + h) * Idot, Idot};
    rk4_step(s, Eigen::Vector3d::Zero(), in, h);
    InertiaSamples no_idot = in;
    no_idot.rate.setZero();
    rk4_step(wrong, Eigen::Vector3d::Zero(), no_idot, h);
  }
  const Eigen::Matrix3d I1 = I0 + 100.0 * Idot;
  // drift bound with the rate scale ||w|| + ||I^-1 Idot|| (the Idot term enters like w)
  const double rate = s.omega.norm() + (I0.inverse() * Idot).norm();
  EXPECT_LE((inertial_momentum(s, I1) - H0).norm() / H0.norm(), rk4_drift_bound(rate, h, 200 * 100));
  EXPECT_GT((inertial_momentum(wrong, I1) - H0).norm() / H0.norm(), 0.1);  // the design model's Eq. 21 would drift
}

TEST(TruthModel, EulerAnglesRoundTripThroughTheQuaternion) {
  for (double phi : {-2.5, -0.4, 0.0, 1.0, 3.0}) {
    for (double theta : {-1.4, -0.5, 0.0, 0.8, 1.5}) {
      for (double psi : {-3.0, -1.0, 0.2, 2.9}) {
        const Eigen::Vector3d e(phi, theta, psi);
        // the rotation-matrix entries carry ~10 u; asin and atan2 amplify them by 1 / cos(theta)
        // near the vertical, and angles are of size <= pi: k = 10 on (1 / cos(theta) + pi)
        EXPECT_LE((euler_321(quaternion_from_euler_321(e)) - e).cwiseAbs().maxCoeff(),
                  tol::bound(10, 1.0 / std::cos(theta) + std::numbers::pi));
      }
    }
  }
}

// Eq. (23): gamma-dot = S(gamma) omega. Differentiate the Euler angles extracted from
// the integrated quaternion and compare, at pitch angles away from 90 deg.
TEST(TruthModel, EulerRatesFromQuaternionMatchEq23AwayFromGimbalLock) {
  for (double theta0 : {0.0, 30.0, 60.0, 80.0}) {
    RigidBodyState s;
    s.q = quaternion_from_euler_321(Eigen::Vector3d(0.2, theta0 * kDeg, -0.4));
    s.omega = Eigen::Vector3d(0.03, -0.02, 0.04);
    const auto in = InertiaSamples::constant(vehicle_like_inertia());
    const double h = 1e-3;
    for (int k = 0; k < 200; ++k) {
      const Eigen::Vector3d g0 = euler_321(s.q);
      const Eigen::Vector3d predicted = euler_rate_matrix(g0) * s.omega;
      RigidBodyState fwd = s, bwd = s;
      bwd.omega = -s.omega;  // backward step: reverse the motion (torque-free, symmetric)
      rk4_step(fwd, Eigen::Vector3d::Zero(), in, h);
      rk4_step(bwd, Eigen::Vector3d::Zero(), in, h);
      const Eigen::Vector3d numeric = (euler_321(fwd.q) - euler_321(bwd.q)) / (2 * h);
      // central difference: truncation h^2 / 6 times the third derivative of the angles,
      // <= 6 ||w||^3 / cos^3(theta) (each derivative of S(gamma) gains a 1 / cos(theta)),
      // plus the rounding of the extracted angles (tol::bound(10, 1 / cos + pi) each, see
      // the round-trip test) over 2h, sqrt 3 for the norm; RK4's own local error
      // ((w h)^5) is below both.
      const double c = std::cos(g0[1]), wn = s.omega.norm();
      const double fd = h * h / 6.0 * 6.0 * std::pow(wn / c, 3) +
                        std::sqrt(3.0) * 2.0 * tol::bound(10, 1.0 / c + std::numbers::pi) / (2 * h);
      ASSERT_LE((numeric - predicted).norm(), fd) << "theta0 " << theta0;
      s = fwd;
    }
  }
}

TEST(TruthModel, ErrorAnglesEqualEulerDifferencesToFirstOrderNearLevel) {
  const Eigen::Vector3d cmd(0.0, 0.0, 0.0);
  const Eigen::Vector3d d(0.01, -0.02, 0.015);
  const Eigen::Vector3d e = error_angles(quaternion_from_euler_321(cmd + d), quaternion_from_euler_321(cmd));
  EXPECT_LT((e - d).norm(), 1e-3 * d.norm());  // a model property (first order), not rounding
}

TEST(TruthModel, ErrorAnglesStaySmallAtVerticalWhereEulerAnglesJump) {
  // Vertical: a tiny rotation about the body x axis (up) swaps roll/yaw splits wildly
  const Eigen::Quaterniond q_cmd = quaternion_from_euler_321(Eigen::Vector3d(0, 90 * kDeg, 0));
  const Eigen::Quaterniond q = q_cmd * Eigen::Quaterniond(Eigen::AngleAxisd(1e-3, Eigen::Vector3d(0.6, 0.0, 0.8)));
  const Eigen::Vector3d e = error_angles(q, q_cmd);
  EXPECT_LT(e.norm(), 1.1e-3);  // model property: |e| = the 1e-3 rad rotation to first order (+-10%)
  EXPECT_GT(e.norm(), 0.9e-3);
  EXPECT_TRUE(euler_321(q).allFinite());
}

}  // namespace

namespace {

// The factored inertia's solve I x = r: the plane-of-symmetry closed form and the
// LDLT fallback both satisfy the residual to roundoff and agree with a partial-pivot
// LU of the same tensor (an independent factorization).
double solve_rel_error(const Eigen::Matrix3d& I, const Eigen::Vector3d& r) {
  const FactoredInertia f(I);
  const Eigen::Vector3d x = f.solve(r);
  const Eigen::Vector3d ref = I.partialPivLu().solve(r);
  return (x - ref).norm() / ref.norm();
}

// Both solves are backward stable (3x3 LU / LDLT / closed form: backward error <= 3n u =
// 9 u each, Higham Thm 9.4), so each is within 9 u cond_2(I) of the exact x: together
// k = 9 eps cond_2(I), a coupled tensor (larger cond) gets a looser bound.
double solve_bound(const Eigen::Matrix3d& I) {
  const Eigen::Vector3d sv = Eigen::JacobiSVD<Eigen::Matrix3d>(I).singularValues();
  return tol::bound(9, sv(0) / sv(2));
}

}  // namespace

TEST(TruthModel, FactoredInertiaSolveMatchesLuForSymmetricPlaneAndGeneralTensors) {
  const Eigen::Vector3d r(3.0e5, -1.2e6, 7.0e4);
  EXPECT_LE(solve_rel_error(vehicle_like_inertia(), r), solve_bound(vehicle_like_inertia()));  // closed form
  Eigen::Matrix3d J = vehicle_like_inertia();
  J(0, 1) = J(1, 0) = 2.0e4;  // off the plane-of-symmetry form: LDLT
  J(1, 2) = J(2, 1) = -3.0e4;
  EXPECT_LE(solve_rel_error(J, r), solve_bound(J));
  // a strongly coupled x-z pair (det = Ixx Izz - Ixz^2 small relative to Ixx Izz)
  Eigen::Matrix3d K = vehicle_like_inertia();
  K(0, 2) = K(2, 0) = -0.99 * std::sqrt(K(0, 0) * K(2, 2));
  EXPECT_LE(solve_rel_error(K, r), solve_bound(K));
}
