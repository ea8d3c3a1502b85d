// verify/tests/support/lyapunov_condition.hpp -- the exact Frobenius-norm condition
// number of the Lyapunov operator L(T) = T A + A^T T on symmetric matrices, computed
// independently of thetad (dense assembly + SVD), for tolerances of Lyapunov solutions:
// a backward-stable solve has ||T^ - T||_F / ||T||_F <= k eps kappa_F(L) to first order
// (perturbation theory of the linear map L, e.g. Higham Sec. 16.3). Header-only, Eigen
// only. Cost O(nv^3), nv = n(n+1)/2: tests only, n up to a few dozen.
#pragma once

#include <Eigen/Core>
#include <Eigen/SVD>

#include <cmath>

namespace thetad::test {

/// ||L||_{F->F}, ||L^-1||_{F->F} and kappa_F = their product, for L(T) = T A + A^T T on
/// symmetric n x n matrices. With D = diag(1 on diagonal vech entries, sqrt 2 off them),
/// ||T||_F = ||D vech T||_2, so the norms are the extreme singular values of D L_h D^-1.
struct LyapunovConditioning {
  double norm = 0.0;          ///< ||L||
  double inverse_norm = 0.0;  ///< ||L^-1|| (inf if singular)
  double kappa = 0.0;         ///< ||L|| ||L^-1||
};

inline LyapunovConditioning lyapunov_conditioning(const Eigen::MatrixXd& A) {
  const Eigen::Index n = A.rows(), nv = n * (n + 1) / 2;
  Eigen::MatrixXd lh(nv, nv);
  Eigen::VectorXd d(nv);
  for (Eigen::Index l = 0, col = 0; l < n; ++l)
    for (Eigen::Index k = 0; k <= l; ++k, ++col) {
      Eigen::MatrixXd E = Eigen::MatrixXd::Zero(n, n);
      E(k, l) = E(l, k) = 1.0;
      const Eigen::MatrixXd LE = E * A + A.transpose() * E;
      for (Eigen::Index j = 0, row = 0; j < n; ++j)
        for (Eigen::Index i = 0; i <= j; ++i, ++row) lh(row, col) = LE(i, j);
      d(col) = k == l ? 1.0 : std::sqrt(2.0);
    }
  // The basis column (k, l) is E_kl + E_lk (Frobenius norm sqrt 2 off the diagonal).
  const Eigen::MatrixXd w = d.asDiagonal() * lh * d.cwiseInverse().asDiagonal();
  const Eigen::VectorXd sv = Eigen::JacobiSVD<Eigen::MatrixXd>(w).singularValues();
  LyapunovConditioning c;
  c.norm = sv(0);
  c.inverse_norm = sv(nv - 1) > 0.0 ? 1.0 / sv(nv - 1) : INFINITY;
  c.kappa = c.norm * c.inverse_norm;
  return c;
}

}  // namespace thetad::test
