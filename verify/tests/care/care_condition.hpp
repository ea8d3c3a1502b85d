// verify/tests/care/care_condition.hpp -- a condition estimate of the CARE
// A^T X + X A - X G X + Q = 0 at its stabilizing solution X, computed independently of
// the solvers under test (one Lyapunov solve with thetad::solve_lyapunov), for test
// tolerances. Header-only; used by verify/tests/care and verify/tests/sdre_variants.
//
// First-order perturbation theory (Byers 1985, "Numerical condition of the algebraic
// Riccati equation"; Kenney & Hewer 1990): with Acl = A - G X and the Lyapunov operator
// Om(Z) = Acl^T Z + Z Acl, perturbing (A, G, Q) by relative eta moves X by
//   ||dX|| / ||X|| <~ kappa * eta,
//   kappa = ||Om^-1|| (||Q|| + 2 ||A|| ||X|| + ||G|| ||X||^2) / ||X||.
// For Hurwitz Acl, Om^-1(W) = integral of e^{Acl^T t} (-W) e^{Acl t} is a positive map, so
// its induced spectral norm is attained at W = I: ||Om^-1||_2 = ||P||_2 with
// Acl^T P + P Acl = -I. Spectral norms throughout. A backward-stable solver has eta of a
// few n eps, so a computed X is within k n eps kappa of the exact one (k stated at each use).
#pragma once

#include <Eigen/Core>
#include <Eigen/Eigenvalues>

#include <thetad/lyapunov.hpp>

#include <cmath>
#include <limits>
#include <stdexcept>

namespace thetad::test {

/// Spectral norm of a symmetric matrix (largest |eigenvalue|).
inline double sym_norm2(const Eigen::MatrixXd& S) {
  const Eigen::MatrixXd Ss = 0.5 * (S + S.transpose());
  return Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(Ss, Eigen::EigenvaluesOnly)
      .eigenvalues()
      .cwiseAbs()
      .maxCoeff();
}

/// Spectral norm of a general matrix (largest singular value, via ||M^T M||_2).
inline double norm2(const Eigen::MatrixXd& M) {
  return std::sqrt(sym_norm2(M.transpose() * M));
}

/// kappa of the file comment at (A, G, Q, X); +inf if A - G X is not Hurwitz enough for
/// the Lyapunov solve.
inline double care_condition(const Eigen::MatrixXd& A, const Eigen::MatrixXd& G,
                             const Eigen::MatrixXd& Q, const Eigen::MatrixXd& X) {
  const Eigen::MatrixXd Acl = A - G * X;
  const Eigen::Index n = A.rows();
  Eigen::MatrixXd P;
  try {
    // solve_lyapunov: T Acl + Acl^T T = W.
    P = thetad::solve_lyapunov(Acl, Eigen::MatrixXd(-Eigen::MatrixXd::Identity(n, n)));
  } catch (const std::invalid_argument&) {
    return std::numeric_limits<double>::infinity();
  }
  const double x = sym_norm2(X);
  if (!(x > 0.0)) return std::numeric_limits<double>::infinity();
  return sym_norm2(P) * (sym_norm2(Q) + 2.0 * norm2(A) * x + sym_norm2(G) * x * x) / x;
}

}  // namespace thetad::test
