// Unit tests of the online SDRE reference (reference/include/thetad/reference/sdre.hpp).
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"  // GCC 12 false positive in Eigen rcond (CareSolver<9>)
#pragma GCC diagnostic ignored "-Wrestrict"  // GCC 12 false positive on "literal" + std::string at -O3
#endif
#include <gtest/gtest.h>

#include <Eigen/Dense>

#include <cmath>
#include <random>

#include "../theta_d/test_models.hpp"
#include "thetad/reference/sdre.hpp"
#include "thetad/rlv_model.hpp"

namespace {

using thetad::ControlStatus;
using thetad::RlvAttitudeModel;
using thetad::reference::SdreController;
using Eigen::MatrixXd;

double care_residual(const MatrixXd& F, const MatrixXd& G, const MatrixXd& Q, const MatrixXd& P) {
  const MatrixXd R = F.transpose() * P + P * F - P * G * P + Q;
  return R.norm() / (2 * (P * F).norm() + (P * G * P).norm() + Q.norm());
}

TEST(Sdre, RlvGainSolvesTheStateDependentRiccatiEquationAtRandomStates) {
  const thetad::RlvDesignParameters p;
  SdreController<RlvAttitudeModel> s(thetad::make_rlv_model(p), thetad::make_rlv_design(p));
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> th(0.2, 1.5), sm(-0.3, 0.3), w(-0.05, 0.05);
  Eigen::Matrix3d I;
  I << 1.2e6, 0, -6e4, 0, 4.8e6, 0, -6e4, 0, 5.3e6;
  for (int k = 0; k < 20; ++k) {
    s.model().set_inertia(I);
    s.model().set_sensed_attitude(Eigen::Vector3d(sm(rng), th(rng), sm(rng)));
    const auto x = thetad::rlv_state(Eigen::Vector3d(sm(rng), sm(rng), sm(rng)), Eigen::Vector3d(w(rng), w(rng), w(rng)),
                                     Eigen::Vector3d(sm(rng), sm(rng), sm(rng)));
    RlvAttitudeModel::StateMatrix P, F, G;
    Eigen::Vector3d u;
    ASSERT_EQ(s.gain(x, 1.0, P), ControlStatus::Ok);
    ASSERT_EQ(s.control(x, 1.0, u), ControlStatus::Ok);
    EXPECT_TRUE(s.care_result().ok());
    EXPECT_FALSE(s.holding_last_gain());
    s.model().F(x, 1.0, F);
    s.model().G(G);
    EXPECT_LE(care_residual(F, G, s.design().Q, P), 1e-9);
    EXPECT_LT(Eigen::EigenSolver<MatrixXd>(MatrixXd(F - G * P)).eigenvalues().real().maxCoeff(), 0.0);
    const Eigen::Vector3d expect = -I * p.g_omega * (P * x).segment<3>(3);  // u = -R^-1 B^T P x
    EXPECT_LE((u - expect).norm(), 1e-12 * expect.norm());
  }
}

TEST(Sdre, ScalarCubicGainIsTheAnalyticOptimum) {
  using M = thetad::test::CubicScalarModel;
  thetad::ThetaDDesign<1, 1> d;
  d.Q << 1.0;
  d.R << 1.0;
  d.A0 << 1.0;
  d.g0 << 1.0;
  d.terms = 0;
  SdreController<M> s(M{}, d);
  for (double x : {-2.0, -0.7, 0.1, 0.5, 1.0, 1.5, 3.0}) {
    M::StateVector xv;
    xv << x;
    M::StateMatrix P;
    M::InputVector u;
    ASSERT_EQ(s.gain(xv, 0.0, P), ControlStatus::Ok);
    ASSERT_EQ(s.control(xv, 0.0, u), ControlStatus::Ok);
    EXPECT_NEAR(P(0, 0), M::optimal_gain(x), 1e-12 * M::optimal_gain(x));
    EXPECT_NEAR(u(0), -M::optimal_gain(x) * x, 1e-12 * std::abs(x) * M::optimal_gain(x));
  }
}

// x' = [1 0; 0 -1] x + [x1; 0] u: the unstable mode is uncontrollable where x1 = 0.
class LosesStabilizability : public thetad::SdcTypes<2, 1> {
 public:
  [[nodiscard]] int states() const noexcept { return 2; }
  [[nodiscard]] int inputs() const noexcept { return 1; }
  void F(const StateVector&, double, StateMatrix& F) const noexcept { F << 1.0, 0.0, 0.0, -1.0; }
  void B(const StateVector& x, double, InputMatrix& B) const noexcept { B << x(0), 0.0; }
};

TEST(Sdre, FailedSolveIsReportedAndHoldsTheLastGood) {
  thetad::ThetaDDesign<2, 1> d;
  d.Q.setIdentity();
  d.R << 1.0;
  d.A0 << 1.0, 0.0, 0.0, -1.0;
  d.g0 << 1.0, 0.0;
  d.terms = 0;
  SdreController<LosesStabilizability> s(LosesStabilizability{}, d);
  LosesStabilizability::StateVector bad(0.0, 1.0), good(1.0, 1.0);
  LosesStabilizability::StateMatrix P;
  LosesStabilizability::InputVector u;
  // before any success: P = 0, u = 0
  EXPECT_EQ(s.control(bad, 0.0, u), ControlStatus::RiccatiFailed);
  EXPECT_TRUE(s.holding_last_gain());
  EXPECT_FALSE(s.care_result().ok());
  EXPECT_EQ(u(0), 0.0);
  EXPECT_EQ(s.gain(bad, 0.0, P), ControlStatus::RiccatiFailed);
  EXPECT_EQ(P, LosesStabilizability::StateMatrix::Zero());
  // a good state, then a bad one: the last good P is held and applied
  ASSERT_EQ(s.gain(good, 0.0, P), ControlStatus::Ok);
  const LosesStabilizability::StateMatrix Pgood = P;
  LosesStabilizability::StateVector near_bad(0.0, 2.0);
  EXPECT_EQ(s.gain(near_bad, 0.0, P), ControlStatus::RiccatiFailed);
  EXPECT_EQ(P, Pgood);
  EXPECT_EQ(s.control(near_bad, 0.0, u), ControlStatus::RiccatiFailed);
  EXPECT_TRUE(std::isfinite(u(0)));
  EXPECT_EQ(u(0), 0.0);  // B(x) = 0 there: -R^-1 B^T P_last x = 0
}

TEST(Sdre, StateDependentBControlIsMinusRinvBTransposePx) {
  using Dyn = thetad::test::AffineSdcModel<Eigen::Dynamic, Eigen::Dynamic>;
  const Dyn m(6, 2, 8);
  const auto d = m.design(0, 9);
  SdreController<Dyn> s(m, d);
  Eigen::VectorXd x = Eigen::VectorXd::Constant(6, 0.05);
  MatrixXd P(6, 6), F(6, 6), B(6, 2);
  Eigen::VectorXd u(2);
  ASSERT_EQ(s.gain(x, 0.0, P), ControlStatus::Ok);
  ASSERT_EQ(s.control(x, 0.0, u), ControlStatus::Ok);
  m.F(x, 0.0, F);
  m.B(x, 0.0, B);
  const MatrixXd Rinv = d.R.inverse();
  EXPECT_LE(care_residual(F, B * Rinv * B.transpose(), d.Q, P), 1e-10);  // Schur method, unscaled
  const Eigen::VectorXd expect = -Rinv * B.transpose() * P * x;
  EXPECT_LE((u - expect).norm(), 1e-12 * expect.norm());
  Eigen::VectorXd xn = x;
  xn(2) = std::nan("");
  EXPECT_EQ(s.control(xn, 0.0, u), ControlStatus::NonFiniteInput);
  EXPECT_EQ(u, Eigen::VectorXd::Zero(2));
  xn.setConstant(std::numeric_limits<double>::max());
  EXPECT_EQ(s.gain(xn, 0.0, P), ControlStatus::NonFiniteModel);
}

}  // namespace
