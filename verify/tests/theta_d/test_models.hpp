// SDC test models shared by the theta-D and SDRE tests (not part of the library).
//  * AffineSdcModel<N, M>: F(x) = A0 + sum_k x_k A_k, B(x) = g0 + sum_k x_k B_k with random
//    data (fixed or dynamic sizes) -- a control-affine system whose B depends on x, so the
//    g~ terms of the recursion matter.
//  * DoylePrimbsModel: the oscillator of Doyle & Primbs with a family of SDC factorizations
//    A_beta = A + beta [[0, 0], [-x2, x1]] (beta = 0: the natural one).
//  * CubicScalarModel: x' = x - x^3 + u, F = 1 - x^2, B = 1.
#pragma once

#include <Eigen/Core>

#include <cmath>
#include <numbers>
#include <random>
#include <utility>
#include <vector>

#include "thetad/sdc_model.hpp"
#include "thetad/theta_d.hpp"

namespace thetad::test {

inline Eigen::MatrixXd random_matrix(Eigen::Index r, Eigen::Index c, std::mt19937& rng, double scale = 1.0) {
  std::normal_distribution<double> nd(0.0, scale);
  Eigen::MatrixXd m(r, c);
  for (Eigen::Index j = 0; j < c; ++j)
    for (Eigen::Index i = 0; i < r; ++i) m(i, j) = nd(rng);
  return m;
}

template <int N, int M>
class AffineSdcModel : public SdcTypes<N, M> {
 public:
  using typename SdcTypes<N, M>::StateVector;
  using typename SdcTypes<N, M>::StateMatrix;
  using typename SdcTypes<N, M>::InputMatrix;
  using typename SdcTypes<N, M>::InputWeight;

  AffineSdcModel(int n, int m, unsigned seed) : n_(n), m_(m) {
    std::mt19937 rng(seed);
    A0_ = random_matrix(n, n, rng);
    g0_ = random_matrix(n, m, rng);
    for (int k = 0; k < n; ++k) {
      A_.push_back(StateMatrix(random_matrix(n, n, rng, 0.5)));
      B_.push_back(InputMatrix(random_matrix(n, m, rng, 0.5)));
    }
  }
  [[nodiscard]] int states() const noexcept { return n_; }
  [[nodiscard]] int inputs() const noexcept { return m_; }
  void F(const StateVector& x, double /*t*/, StateMatrix& F) const noexcept {
    F = A0_;
    for (int k = 0; k < n_; ++k) F.noalias() += x(k) * A_[static_cast<std::size_t>(k)];
  }
  void B(const StateVector& x, double /*t*/, InputMatrix& B) const noexcept {
    B = g0_;
    for (int k = 0; k < n_; ++k) B.noalias() += x(k) * B_[static_cast<std::size_t>(k)];
  }
  /// A design with A0 = F(0), g0 = B(0), random Q >= 0 (rank n) and R > 0, k_i = 0.
  [[nodiscard]] ThetaDDesign<N, M> design(int terms, unsigned seed) const {
    std::mt19937 rng(seed);
    ThetaDDesign<N, M> d;
    const Eigen::MatrixXd q = random_matrix(n_, n_, rng);
    d.Q = q * q.transpose() + Eigen::MatrixXd::Identity(n_, n_);
    const Eigen::MatrixXd r = random_matrix(m_, m_, rng);
    d.R = r * r.transpose() + Eigen::MatrixXd::Identity(m_, m_);
    d.A0 = A0_;
    d.g0 = g0_;
    d.terms = terms;
    d.k.assign(static_cast<std::size_t>(terms), 0.0);
    d.a.assign(static_cast<std::size_t>(terms), 0.0);
    return d;
  }

 private:
  int n_, m_;
  StateMatrix A0_;
  InputMatrix g0_;
  std::vector<StateMatrix> A_;
  std::vector<InputMatrix> B_;
};

/// A model that declares its structure (DeclaresFVariation): n = 6, m = 2,
///   F(x) = A0 + tanh(x_0 + x_3) D,  D nonzero only in rows {1, 2, 4} x columns {0, 3};
///   B(x) = g0 + x_1 Bv,  g0 and Bv zero in rows 4, 5 (so G0 = g0 R^-1 g0^T has zero rows
///   4, 5 and the G0-support structure applies; with x_1 != 0, g~ != 0).
/// A0 is block upper triangular with a Hurwitz (4..5, 4..5) block, so (A0, g0) is
/// stabilizable although rows 4, 5 of g0 vanish. Fixed or dynamic sizes (n = 6, m = 2).
template <int N, int M>
class BlockSdcModel : public SdcTypes<N, M> {
 public:
  using typename SdcTypes<N, M>::StateVector;
  using typename SdcTypes<N, M>::StateMatrix;
  using typename SdcTypes<N, M>::InputMatrix;

  explicit BlockSdcModel(unsigned seed, std::vector<int> rows = {1, 2, 4}, std::vector<int> cols = {0, 3})
      : rows_(std::move(rows)), cols_(std::move(cols)) {
    std::mt19937 rng(seed);
    A0_ = random_matrix(6, 6, rng, 0.5);
    A0_.block(4, 0, 2, 4).setZero();
    A0_.block(4, 4, 2, 2) << -1.0, 0.3, -0.2, -2.0;
    D_ = StateMatrix::Zero(6, 6);
    for (int i : {1, 2, 4})
      for (int j : {0, 3}) D_(i, j) = std::normal_distribution<double>(0.0, 0.5)(rng);
    g0_ = InputMatrix::Zero(6, 2);
    g0_.topRows(4) = random_matrix(4, 2, rng);
    Bv_ = InputMatrix::Zero(6, 2);
    Bv_.topRows(4) = random_matrix(4, 2, rng, 0.5);
  }
  [[nodiscard]] int states() const noexcept { return 6; }
  [[nodiscard]] int inputs() const noexcept { return 2; }
  void F(const StateVector& x, double /*t*/, StateMatrix& F) const noexcept {
    F = A0_;
    F.noalias() += std::tanh(x(0) + x(3)) * D_;
  }
  void B(const StateVector& x, double /*t*/, InputMatrix& B) const noexcept {
    B = g0_;
    B.noalias() += x(1) * Bv_;
  }
  [[nodiscard]] SdcVariation f_variation() const { return {rows_, cols_}; }
  [[nodiscard]] ThetaDDesign<N, M> design(int terms, double k, double a) const {
    ThetaDDesign<N, M> d;
    d.Q = StateMatrix::Identity(6, 6);
    d.R = Eigen::Matrix<double, M, M>::Identity(2, 2);
    d.R(0, 1) = d.R(1, 0) = 0.2;
    d.A0 = A0_;
    d.g0 = g0_;
    d.terms = terms;
    d.k.assign(static_cast<std::size_t>(terms), k);
    d.a.assign(static_cast<std::size_t>(terms), a);
    return d;
  }

 private:
  std::vector<int> rows_, cols_;
  StateMatrix A0_, D_;
  InputMatrix g0_, Bv_;
};

/// x1' = x2, x2' = -x1 (pi/2 + atan 5 x1) - 5 x1^2 / (2 (1 + 25 x1^2)) + 4 x2 + 3 u,
/// cost int x2^2 + u^2 dt; V(x) = x1^2 (pi/2 + atan 5 x1) + x2^2, u* = -3 x2.
class DoylePrimbsModel : public SdcTypes<2, 1> {
 public:
  explicit DoylePrimbsModel(double beta = 0.0) : beta_(beta) {}
  [[nodiscard]] int states() const noexcept { return 2; }
  [[nodiscard]] int inputs() const noexcept { return 1; }
  /// a(x1) with f2 = a(x1) x1 + 4 x2 (natural factorization).
  [[nodiscard]] static double a21(double x1) noexcept {
    return -(std::numbers::pi / 2 + std::atan(5.0 * x1)) - 5.0 * x1 / (2.0 * (1.0 + 25.0 * x1 * x1));
  }
  void F(const StateVector& x, double /*t*/, StateMatrix& F) const noexcept {
    F << 0.0, 1.0, a21(x(0)) - beta_ * x(1), 4.0 + beta_ * x(0);
  }
  void B(const StateVector& /*x*/, double /*t*/, InputMatrix& B) const noexcept { B << 0.0, 3.0; }
  [[nodiscard]] static StateVector f(const StateVector& x, double u) noexcept {
    StateVector d;
    d << x(1), a21(x(0)) * x(0) + 4.0 * x(1) + 3.0 * u;
    return d;
  }
  [[nodiscard]] static double value(const StateVector& x) noexcept {
    return x(0) * x(0) * (std::numbers::pi / 2 + std::atan(5.0 * x(0))) + x(1) * x(1);
  }

 private:
  double beta_;
};

/// x' = x - x^3 + u, cost int x^2 + u^2 dt. SDC: F = 1 - x^2, B = 1.
class CubicScalarModel : public SdcTypes<1, 1> {
 public:
  [[nodiscard]] int states() const noexcept { return 1; }
  [[nodiscard]] int inputs() const noexcept { return 1; }
  void F(const StateVector& x, double /*t*/, StateMatrix& F) const noexcept { F(0, 0) = 1.0 - x(0) * x(0); }
  void B(const StateVector& /*x*/, double /*t*/, InputMatrix& B) const noexcept { B(0, 0) = 1.0; }
  /// Optimal (and SDRE) gain p(x) = a + sqrt(a^2 + 1), a = 1 - x^2: V'(x) = 2 p(x) x.
  /// For a < 0 the sum cancels (a = -8: it loses ~2.4 of the 16 digits), so it is
  /// evaluated as 1 / (sqrt(a^2 + 1) - a) there: accurate to a few roundings for every x.
  [[nodiscard]] static double optimal_gain(double x) noexcept {
    const double a = 1.0 - x * x;
    const double r = std::sqrt(a * a + 1.0);
    return a >= 0.0 ? a + r : 1.0 / (r - a);
  }
};

}  // namespace thetad::test
