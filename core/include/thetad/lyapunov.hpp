// thetad/lyapunov.hpp -- general continuous Lyapunov equation, Bartels-Stewart.
//
// Equation (sign convention, the same as the theta-D operator L(T) = T Acl + Acl^T T):
//     T A + A^T T = W,      W = W^T  ->  T = T^T.
// (For a Hurwitz A and W = -Q <= 0 this gives the usual T >= 0 of A^T T + T A + Q = 0.)
//
// Algorithm: Bartels & Stewart (1972), "Solution of the matrix equation AX + XB = C",
// CACM 15(9). Real Schur form A = U S U^T (Eigen::RealSchur), transformed right-hand side
// W~ = U^T W U, quasi-triangular Sylvester solve S^T T~ + T~ S = W~ (LAPACK dtrsyl),
// back-transformation T = U T~ U^T, symmetrized.
// Cost: ~ 25 n^3 (Schur) + ~ 2 n^3 (Sylvester) + 6 n^3 (transformations) flops; allocates.
// The operator T -> T A + A^T T is nonsingular iff lambda_i + lambda_j != 0 for all
// eigenvalues of A; this is checked (see LyapunovOptions::singular_tol) before solving.
// (The allocation-free fixed-Acl operator used online is LyapunovOperator<N> in
// thetad/lyapunov_operator.hpp.)
#pragma once

#include <Eigen/Core>

#include <limits>

namespace thetad {

/// Settings of solve_lyapunov.
struct LyapunovOptions {
  /// The operator counts as singular when min_{i,j} |lambda_i + lambda_j| <=
  /// singular_tol * ||A||_F. k = 1e3 (tol ~ 2.2e-13): computed eigenvalues carry an error
  /// ~ eps ||A|| times their condition number; 1e3 leaves room for moderately
  /// non-normal A while still rejecting an operator whose inverse would amplify rounding
  /// errors beyond ~1e-3 relative.
  double singular_tol = 1e3 * std::numeric_limits<double>::epsilon();
  /// W counts as symmetric when ||W - W^T||_F <= symmetry_tol * ||W||_F. k = 100: W is
  /// usually assembled from products whose rounding breaks exact symmetry by ~n eps.
  double symmetry_tol = 1e2 * std::numeric_limits<double>::epsilon();

  /// Throws std::invalid_argument unless both tolerances are finite and in [0, 1).
  void validate() const;
};

namespace detail {
/// Dynamic-size implementation of solve_lyapunov (core/src/lyapunov.cpp).
[[nodiscard]] Eigen::MatrixXd solve_lyapunov_dynamic(const Eigen::Ref<const Eigen::MatrixXd>& A,
                                                     const Eigen::Ref<const Eigen::MatrixXd>& W,
                                                     const LyapunovOptions& opts);
}  // namespace detail

/// Solves T A + A^T T = W (see file comment) for any Eigen dense types; the result keeps
/// A's compile-time size (MatrixXd for dynamic A).
/// Throws std::invalid_argument naming the argument when: A is not square or empty,
/// W is not the size of A, A or W has a non-finite entry, W is not symmetric,
/// the operator is (near) singular (lambda_i + lambda_j ~ 0 for eigenvalues of A; the
/// message reports min |lambda_i + lambda_j| / ||A||_F), or the options are invalid.
/// Returns the symmetric T.
template <typename DA, typename DW>
[[nodiscard]] Eigen::Matrix<double, DA::RowsAtCompileTime, DA::RowsAtCompileTime> solve_lyapunov(
    const Eigen::MatrixBase<DA>& A, const Eigen::MatrixBase<DW>& W,
    const LyapunovOptions& opts = {}) {
  const Eigen::MatrixXd Ad = A, Wd = W;
  return detail::solve_lyapunov_dynamic(Ad, Wd, opts);
}

}  // namespace thetad
