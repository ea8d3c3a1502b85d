// Verification specs of thetad::solve_lyapunov: properties on seeded random matrices
// n = 1..30 and agreement with SLICOT SB03MD (independent Bartels-Stewart implementation).
#include <catch2/catch.hpp>

#include <eigen_matchers.hpp>
#include <lyapunov_condition.hpp>
#include <slicot_oracle.hpp>
#include <thetad/lyapunov.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

namespace {

using Eigen::MatrixXd;
using namespace thetad::test;

constexpr double kEps = std::numeric_limits<double>::epsilon();

MatrixXd Rnd(std::mt19937_64& rng, int r, int c) {
  std::normal_distribution<double> nd;
  return MatrixXd::NullaryExpr(r, c, [&] { return nd(rng); });
}

// Residual bound:  ||T A + A^T T - W||_F / (2 ||T A||_F + ||W||_F) <= k n eps kappa,
// kappa = ||A||_F ||T||_F / ||W||_F, k = 10.
// Why: Bartels-Stewart is backward stable in the Schur factorization and the triangular
// solve, but not for the Lyapunov equation as a whole; its residual is bounded by
// ~ n eps ||A|| ||T|| (Higham, Accuracy and Stability, 16.2). Normalizing by ||W||
// leaves the factor kappa >= 1/2. Measured worst over these systems: 0.86 -> k = 10.
double Bound(const MatrixXd& A, const MatrixXd& T, const MatrixXd& W) {
  return 10.0 * A.rows() * kEps * A.norm() * T.norm() / W.norm();
}

TEST_CASE("Lyapunov on seeded random matrices n=1..30: residual within 10 n eps kappa, "
          "T symmetric; Hurwitz A with W < 0 gives T > 0",
          "[lyapunov][property]") {
  std::mt19937_64 rng(7);
  for (int n = 1; n <= 30; ++n) {
    for (int rep = 0; rep < 5; ++rep) {
      INFO("n = " << n << ", rep = " << rep);
      // General A (shifted so that no lambda_i + lambda_j is near 0), symmetric W.
      const MatrixXd A = Rnd(rng, n, n) / std::sqrt(double(n)) - 1.5 * MatrixXd::Identity(n, n);
      const MatrixXd C = Rnd(rng, n, n);
      const MatrixXd W = C + C.transpose();
      const MatrixXd T = thetad::solve_lyapunov(A, W);
      CHECK_THAT(T, SolvesLyapunov(A, W, Bound(A, T, W)));
      // Hurwitz case with W = -C^T C - I < 0: the solution is positive definite.
      const Eigen::VectorXcd ev = Eigen::EigenSolver<MatrixXd>(A, false).eigenvalues();
      if (ev.real().maxCoeff() < 0.0) {
        const MatrixXd Wn = -(C.transpose() * C) - MatrixXd::Identity(n, n);
        const MatrixXd P = thetad::solve_lyapunov(A, Wn);
        CHECK_THAT(P, SolvesLyapunov(A, Wn, Bound(A, P, Wn)));
        // T is symmetrized by construction (asymmetry 0); the eigenvalue check allows the
        // symmetric eigensolver's backward error, k n eps ||P|| (k = 2, Demmel-Kahan QR).
        CHECK_THAT(P, IsSymmetricPsd(2.0 * n * kEps));
        CHECK(Eigen::SelfAdjointEigenSolver<MatrixXd>(P).eigenvalues().minCoeff() > 0.0);
      }
    }
  }
}

// Agreement bound: each solver is backward stable to ~ n eps ||A|| ||T|| in the residual
// (see Bound), so each lies within ||L^-1|| times its residual of the exact T:
//   ||T - T_slicot||_F <= 2 k n eps ||L^-1|| (2 ||A||_F ||T||_F),   k = 10 as in Bound,
// with ||L^-1|| of L(T) = T A + A^T T on symmetric matrices computed exactly per draw
// (lyapunov_condition.hpp): a draw with a smaller sep(A, -A^T) gets a looser bound.
TEST_CASE("Lyapunov agrees with SLICOT SB03MD within the residual bound times ||L^-1||",
          "[lyapunov][oracle]") {
  std::mt19937_64 rng(11);
  double worst = 0.0;  // diff / bound
  for (int n = 1; n <= 30; ++n) {
    for (int rep = 0; rep < 3; ++rep) {
      INFO("n = " << n << ", rep = " << rep);
      // Well conditioned: eigenvalues of A in Re < -1 (sep(A, -A^T) >= ~2).
      const MatrixXd A = Rnd(rng, n, n) / std::sqrt(4.0 * n) - 1.5 * MatrixXd::Identity(n, n);
      const MatrixXd C = Rnd(rng, n, n);
      const MatrixXd W = C + C.transpose();
      const MatrixXd T = thetad::solve_lyapunov(A, W);
      const auto slicot = thetad::oracle::sb03md_lyapunov(A, W);
      REQUIRE(slicot.info == 0);
      const double inv = lyapunov_conditioning(A).inverse_norm;
      const double rel = 2.0 * 10.0 * n * kEps * inv * 2.0 * A.norm() * T.norm() / slicot.X.norm();
      CHECK_THAT(T, IsApprox(slicot.X, rel));
      worst = std::max(worst, (T - slicot.X).norm() / slicot.X.norm() / rel);
    }
  }
  WARN("worst ||T - T_slicot|| / bound = " << worst);
  CHECK(worst <= 1.0);
}

}  // namespace
