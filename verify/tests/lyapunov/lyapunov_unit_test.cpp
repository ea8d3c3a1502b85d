// Unit tests of thetad::solve_lyapunov (T A + A^T T = W, Bartels-Stewart): closed-form
// cases, the sign convention, and message-matched failure paths.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <thetad/lyapunov.hpp>
#include <tolerance.hpp>

#include <Eigen/Eigenvalues>

#include <limits>
#include <stdexcept>
#include <string>
#include <type_traits>

namespace {

using Eigen::MatrixXd;
using ::testing::HasSubstr;

constexpr double kEps = std::numeric_limits<double>::epsilon();
namespace tol = thetad::test::tol;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

template <typename F>
void ExpectInvalidArgument(F&& f, std::initializer_list<std::string> fragments) {
  try {
    f();
    ADD_FAILURE() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    for (const auto& frag : fragments) EXPECT_THAT(e.what(), HasSubstr(frag));
  }
}

TEST(Lyapunov, ScalarEquationGivesWOverTwoA) {
  // 2 a t = w.
  for (const double a : {-3.0, -1e-3, 0.5, 7.0}) {
    const MatrixXd T = thetad::solve_lyapunov(MatrixXd::Constant(1, 1, a),
                                              MatrixXd::Constant(1, 1, 4.0));
    EXPECT_NEAR(T(0, 0), 2.0 / a, 4 * kEps * std::abs(2.0 / a)) << "a = " << a;
  }
}

TEST(Lyapunov, DiagonalAGivesEntrywiseQuotients) {
  // A = diag(a): (T A + A^T T)_ij = T_ij (a_i + a_j)  =>  T_ij = W_ij / (a_i + a_j).
  const Eigen::Vector3d a(-1.0, -2.5, 4.0);
  const MatrixXd W{{1, 2, 3}, {2, -5, 6}, {3, 6, 9}};
  const MatrixXd T = thetad::solve_lyapunov(MatrixXd(a.asDiagonal()), W);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      // k = 4: the sum a_i + a_j, the quotient, the Schur back-transformation (exact for a
      // diagonal A up to one rounding) and the final symmetrization, one rounding each.
      EXPECT_NEAR(T(i, j), W(i, j) / (a(i) + a(j)), tol::bound(4, std::abs(W(i, j) / (a(i) + a(j)))));
}

TEST(Lyapunov, SignConventionIsTATransposedPlusATransposeT) {
  // A non-normal, with a complex pair (exercises the 2x2 Schur blocks):
  // check T A + A^T T = W directly, and that A^T T + T A (same thing) != A T + T A^T.
  const MatrixXd A{{-1, 5, 0}, {-2, -1, 1}, {0, 0, -3}};
  const MatrixXd W{{-2, 1, 0}, {1, -4, 1}, {0, 1, -6}};
  const MatrixXd T = thetad::solve_lyapunov(A, W);
  // Bartels-Stewart residual <= c n eps ||A|| ||T|| (Higham 16.2); c = 10 as measured in
  // lyapunov_spec.cpp (worst 0.86 n eps kappa over n = 1..30), n = 3.
  EXPECT_LE((T * A + A.transpose() * T - W).norm(), tol::bound(10 * 3, A.norm() * T.norm()));
  // Not a tolerance: the other sign convention misses W by O(||W||).
  EXPECT_GT((A * T + T * A.transpose() - W).norm(), 1e-3 * W.norm());
  EXPECT_LE((T - T.transpose()).norm(), 0.0);  // exactly symmetric by construction
  // A Hurwitz and W < 0  =>  T > 0 (Lyapunov's theorem).
  EXPECT_GT(Eigen::SelfAdjointEigenSolver<MatrixXd>(T).eigenvalues().minCoeff(), 0.0);
}

TEST(Lyapunov, FixedSizeInputReturnsFixedSizeResult) {
  const Eigen::Matrix2d A{{-1, 2}, {0, -3}}, W{{-1, 0}, {0, -1}};
  const auto T = thetad::solve_lyapunov(A, W);
  static_assert(std::is_same_v<std::decay_t<decltype(T)>, Eigen::Matrix2d>);
  EXPECT_LE((T * A + A.transpose() * T - W).norm(), tol::bound(10 * 2, A.norm() * T.norm()));  // as above, n = 2
}

TEST(Lyapunov, RejectsNonSquareEmptyAndMismatchedInput) {
  ExpectInvalidArgument([] { (void)thetad::solve_lyapunov(MatrixXd::Zero(2, 3), MatrixXd::Zero(2, 2)); },
                        {"solve_lyapunov", "A must be square", "2x3"});
  ExpectInvalidArgument([] { (void)thetad::solve_lyapunov(MatrixXd(0, 0), MatrixXd(0, 0)); },
                        {"A must be non-empty"});
  ExpectInvalidArgument(
      [] { (void)thetad::solve_lyapunov(-MatrixXd::Identity(2, 2), MatrixXd::Identity(3, 3)); },
      {"W must be 2x2", "3x3"});
}

TEST(Lyapunov, RejectsNonFiniteEntries) {
  MatrixXd A = -MatrixXd::Identity(2, 2);
  A(0, 1) = kNaN;
  ExpectInvalidArgument([&] { (void)thetad::solve_lyapunov(A, MatrixXd::Identity(2, 2)); },
                        {"A must have finite entries"});
  MatrixXd W = MatrixXd::Identity(2, 2);
  W(1, 1) = std::numeric_limits<double>::infinity();
  ExpectInvalidArgument([&] { (void)thetad::solve_lyapunov(-MatrixXd::Identity(2, 2), W); },
                        {"W must have finite entries"});
}

TEST(Lyapunov, RejectsNonSymmetricW) {
  const MatrixXd W{{1, 1}, {0, 1}};
  ExpectInvalidArgument([&] { (void)thetad::solve_lyapunov(-MatrixXd::Identity(2, 2), W); },
                        {"W must be symmetric"});
}

TEST(Lyapunov, RejectsSingularOperatorWhenEigenvaluesSumToZero) {
  // lambda = +-1: lambda_1 + lambda_2 = 0.
  ExpectInvalidArgument(
      [] {
        (void)thetad::solve_lyapunov(MatrixXd{{1, 0}, {0, -1}}, MatrixXd::Identity(2, 2));
      },
      {"singular", "lambda_i + lambda_j ~ 0"});
  // lambda = +-i (complex pair on the axis): lambda + conj(lambda) = 0.
  ExpectInvalidArgument(
      [] {
        (void)thetad::solve_lyapunov(MatrixXd{{0, 1}, {-1, 0}}, MatrixXd::Identity(2, 2));
      },
      {"singular"});
  // A = 0: lambda_i + lambda_j = 0 for every pair.
  ExpectInvalidArgument(
      [] { (void)thetad::solve_lyapunov(MatrixXd::Zero(3, 3), MatrixXd::Identity(3, 3)); },
      {"singular"});
  // Nearly singular: eigenvalues 1 and -(1 - 1e-15).
  ExpectInvalidArgument(
      [] {
        (void)thetad::solve_lyapunov(MatrixXd{{1, 0}, {0, -(1 - 1e-15)}},
                                     MatrixXd::Identity(2, 2));
      },
      {"singular"});
}

TEST(Lyapunov, NonHurwitzButNonsingularOperatorIsSolved) {
  // Eigenvalues 1 and 2: no pair sums to 0, so T exists (T = W / (a_i + a_j)).
  const MatrixXd A{{1, 0}, {0, 2}}, W{{2, 3}, {3, 8}};
  const MatrixXd T = thetad::solve_lyapunov(A, W);
  // T_ij = W_ij / (a_i + a_j) = 1, 1, 2; k = 4 roundings as for the diagonal case above
  EXPECT_NEAR(T(0, 0), 1.0, tol::bound(4, 1.0));
  EXPECT_NEAR(T(0, 1), 1.0, tol::bound(4, 1.0));
  EXPECT_NEAR(T(1, 1), 2.0, tol::bound(4, 2.0));
}

TEST(LyapunovOptions, BadTolerancesAreRejectedByName) {
  thetad::LyapunovOptions o;
  EXPECT_NO_THROW(o.validate());
  o.singular_tol = -1.0;
  ExpectInvalidArgument([&] { o.validate(); }, {"LyapunovOptions::singular_tol"});
  o = thetad::LyapunovOptions{};
  o.symmetry_tol = kNaN;
  ExpectInvalidArgument(
      [&] { (void)thetad::solve_lyapunov(-MatrixXd::Identity(1, 1), MatrixXd::Identity(1, 1), o); },
      {"LyapunovOptions::symmetry_tol"});
}

}  // namespace
