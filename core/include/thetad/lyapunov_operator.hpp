// thetad/lyapunov_operator.hpp -- the constant Lyapunov operator of theta-D, inverted once.
//
// Equation: for a fixed Hurwitz matrix Acl (n x n), the linear operator on symmetric
// matrices
//     L(T) = T Acl + Acl^T T
// is the left-hand side of every theta-D correction equation (paper Eqs. 12-14, with
// Acl = A0 - g0 R^-1 g0^T T0). Its eigenvalues are lambda_i + lambda_j (lambda = eig Acl),
// so it is invertible iff no lambda_i + lambda_j = 0; for Hurwitz Acl they all have
// negative real part.
//
// Algorithm ("one matrix inverse", paper Remark 1): on symmetric matrices L has
// n(n+1)/2 unknowns, vech(T) = the upper triangle of T taken column by column. The
// n(n+1)/2 x n(n+1)/2 matrix L_h with vech(L(T)) = L_h vech(T) is assembled column by
// column from L applied to the symmetric basis matrices, and inverted once (Eigen
// FullPivLU). Online, solve(W) packs vech(W), forms vech(T) = L_h^-1 vech(W) (one
// matrix-vector product, (n(n+1)/2)^2 multiply-adds: 2025 for the RLV's n = 9), and
// unpacks a symmetric T. Unlike an eigenvector basis of Acl this needs no
// diagonalizable Acl and no complex arithmetic; unlike Bartels-Stewart it is a single
// dense product with no data-dependent branches.
//
// Cost: construction O((n(n+1)/2)^3) flops (n = 9: ~1e5) plus an SVD of L_h for the
// condition number; storage (n(n+1)/2)^2 doubles. solve: (n(n+1)/2)^2 + O(n^2) flops,
// noexcept, no heap allocation (fixed n: everything is fixed-size; dynamic n: workspace
// sized in the constructor).
//
// Accuracy: the relative residual ||L(T) - W|| / ||W|| is a small multiple of
// cond(L_h) * eps; condition_number() reports cond_2(L_h).
#pragma once

#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <Eigen/SVD>

#include <cmath>
#include <complex>
#include <limits>
#include <stdexcept>
#include <string>

namespace thetad {

namespace detail {
constexpr int vech_size(int n) { return n == Eigen::Dynamic ? Eigen::Dynamic : n * (n + 1) / 2; }
}  // namespace detail

/// Settings of LyapunovOperator.
struct LyapunovOperatorOptions {
  /// Acl counts as singular for L when min_{i,j} |lambda_i + lambda_j| <=
  /// singular_tol * max(1, ||Acl||_2 estimate). k = 1e4 (~2.2e-12): below this the
  /// correction terms T_i would carry fewer than ~4 correct digits.
  double singular_tol = 1e4 * std::numeric_limits<double>::epsilon();
  /// Throws std::invalid_argument unless singular_tol is finite and in [0, 1).
  void validate() const {
    if (!(singular_tol >= 0.0 && singular_tol < 1.0))
      throw std::invalid_argument("LyapunovOperatorOptions.singular_tol must be in [0, 1), got " +
                                  std::to_string(singular_tol));
  }
};

/// L(T) = T Acl + Acl^T T on symmetric n x n matrices, for a fixed Hurwitz Acl, with its
/// inverse precomputed (see the file comment). N may be Eigen::Dynamic.
template <int N = Eigen::Dynamic>
class LyapunovOperator {
 public:
  static constexpr int kVech = detail::vech_size(N);
  using Matrix = Eigen::Matrix<double, N, N>;
  using VechVector = Eigen::Matrix<double, kVech, 1>;
  using VechMatrix = Eigen::Matrix<double, kVech, kVech>;
  using EigenvalueVector = Eigen::Matrix<std::complex<double>, N, 1>;

  /// Builds and inverts the operator for `acl`.
  /// @throws std::invalid_argument if acl is not square, has the wrong fixed size, is
  ///   empty, has a non-finite entry, is not Hurwitz (some Re lambda_i >= 0), or is
  ///   near-singular for L (min |lambda_i + lambda_j| below options.singular_tol scaled).
  explicit LyapunovOperator(const Matrix& acl, const LyapunovOperatorOptions& options = {})
      : acl_(acl) {
    options.validate();
    const Eigen::Index n = acl.rows();
    if (n < 1 || acl.cols() != n)
      throw std::invalid_argument("LyapunovOperator: Acl must be square and non-empty, got " +
                                  std::to_string(acl.rows()) + "x" + std::to_string(acl.cols()));
    if (!acl.allFinite())
      throw std::invalid_argument("LyapunovOperator: Acl has a non-finite entry");
    n_ = n;
    const Eigen::Index nv = n * (n + 1) / 2;

    Eigen::EigenSolver<Matrix> es(acl, /*computeEigenvectors=*/false);
    if (es.info() != Eigen::Success)
      throw std::invalid_argument("LyapunovOperator: eigenvalues of Acl did not converge");
    eigenvalues_ = es.eigenvalues();
    if (!(eigenvalues_.real().maxCoeff() < 0.0))
      throw std::invalid_argument(
          "LyapunovOperator: Acl must be Hurwitz (all eigenvalues with negative real part); "
          "max Re(lambda) = " + std::to_string(eigenvalues_.real().maxCoeff()));
    double min_sum = std::numeric_limits<double>::infinity();
    double max_sum = 0.0;
    for (Eigen::Index i = 0; i < n; ++i)
      for (Eigen::Index j = i; j < n; ++j) {
        const double s = std::abs(eigenvalues_(i) + eigenvalues_(j));
        min_sum = std::min(min_sum, s);
        max_sum = std::max(max_sum, s);
      }
    min_eigen_sum_ = min_sum;
    max_eigen_sum_ = max_sum;
    const double scale = std::max(1.0, acl.cwiseAbs().rowwise().sum().maxCoeff());
    if (!(min_sum > options.singular_tol * scale))
      throw std::invalid_argument(
          "LyapunovOperator: Acl is near-singular for T Acl + Acl^T T: min |lambda_i + "
          "lambda_j| = " + std::to_string(min_sum));

    // Assemble L_h column by column: column of unknown (k,l), k <= l, is vech(L(E_kl))
    // with E_kl the symmetric basis matrix (ones at (k,l) and (l,k)).
    Eigen::MatrixXd lh(nv, nv);
    Matrix E = Matrix::Zero(n, n), LE(n, n);
    for (Eigen::Index l = 0; l < n; ++l)
      for (Eigen::Index k = 0; k <= l; ++k) {
        E(k, l) = 1.0;
        E(l, k) = 1.0;
        LE.noalias() = E * acl;
        LE.noalias() += acl.transpose() * E;
        E(k, l) = 0.0;
        E(l, k) = 0.0;
        const Eigen::Index col = index(k, l);
        for (Eigen::Index j = 0; j < n; ++j)
          for (Eigen::Index i = 0; i <= j; ++i) lh(index(i, j), col) = LE(i, j);
      }
    Eigen::FullPivLU<Eigen::MatrixXd> lu(lh);
    if (!lu.isInvertible())
      throw std::invalid_argument("LyapunovOperator: the operator T Acl + Acl^T T is singular");
    inverse_ = lu.inverse();
    Eigen::JacobiSVD<Eigen::MatrixXd> svd(lh);
    const auto& sv = svd.singularValues();
    condition_ = sv(0) / sv(sv.size() - 1);
    w_.setZero(nv);
    t_.setZero(nv);
  }

  /// Solves T Acl + Acl^T T = W for symmetric T (W symmetric; only its upper triangle
  /// is read, so an unsymmetric W is treated as its upper-triangle symmetrization).
  /// noexcept, no heap allocation; W and T must be n x n (T may not alias W).
  /// Uses internal workspace: not safe to call concurrently on one object.
  void solve(const Matrix& W, Matrix& T) const noexcept {
    const Eigen::Index n = n_;
    for (Eigen::Index j = 0; j < n; ++j)
      for (Eigen::Index i = 0; i <= j; ++i) w_(index(i, j)) = W(i, j);
    t_.noalias() = inverse_ * w_;
    for (Eigen::Index j = 0; j < n; ++j)
      for (Eigen::Index i = 0; i <= j; ++i) {
        const double v = t_(index(i, j));
        T(i, j) = v;
        T(j, i) = v;
      }
  }

  /// Convenience form of solve(W, T); allocates for dynamic N.
  [[nodiscard]] Matrix solve(const Matrix& W) const {
    Matrix T(n_, n_);
    solve(W, T);
    return T;
  }

  /// Applies the operator: returns T Acl + Acl^T T (allocates for dynamic N).
  [[nodiscard]] Matrix apply(const Matrix& T) const {
    Matrix W = T * acl_;
    W.noalias() += acl_.transpose() * T;
    return W;
  }

  [[nodiscard]] Eigen::Index size() const noexcept { return n_; }
  /// The closed-loop matrix Acl the operator was built for.
  [[nodiscard]] const Matrix& closed_loop_matrix() const noexcept { return acl_; }
  /// Eigenvalues of Acl.
  [[nodiscard]] const EigenvalueVector& eigenvalues() const noexcept { return eigenvalues_; }
  /// 2-norm condition number of the n(n+1)/2 x n(n+1)/2 operator matrix L_h.
  [[nodiscard]] double condition_number() const noexcept { return condition_; }
  /// min and max over i <= j of |lambda_i + lambda_j| (the operator's eigenvalue moduli).
  [[nodiscard]] double min_eigenvalue_sum() const noexcept { return min_eigen_sum_; }
  [[nodiscard]] double max_eigenvalue_sum() const noexcept { return max_eigen_sum_; }
  /// The precomputed inverse L_h^-1 acting on vech (upper triangle, column by column).
  [[nodiscard]] const VechMatrix& inverse_matrix() const noexcept { return inverse_; }

  /// Position of the upper-triangle entry (i, j), i <= j, in vech order.
  [[nodiscard]] static constexpr Eigen::Index index(Eigen::Index i, Eigen::Index j) noexcept {
    return j * (j + 1) / 2 + i;
  }

 private:
  Eigen::Index n_ = 0;
  Matrix acl_;
  EigenvalueVector eigenvalues_;
  VechMatrix inverse_;
  double condition_ = 0.0;
  double min_eigen_sum_ = 0.0;
  double max_eigen_sum_ = 0.0;
  mutable VechVector w_, t_;
};

}  // namespace thetad
