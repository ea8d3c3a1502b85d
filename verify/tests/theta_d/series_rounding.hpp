// A first-order, a-priori bound on how far two floating-point evaluations of the theta-D
// series (Eqs. 12-14 with the eps_i damping of Eqs. 18-20, P = T0 + ... + TK of Eq. 34,
// the costate lambda = P x of Eqs. 15/33) may lie apart: the structured online path and
// the general dense recursion compute the same exact quantities with different operation
// orders, so |P_structured - P_general| <= (error of one path) + (error of the other).
// Everything is computed per draw from the problem instance: the inverse of the Lyapunov
// operator (its conditioning, fixed by Acl = A0 - G0 T0), A~(x, t), M1, M2, G0, the series
// terms T_i and eps_i(t). A harder draw (larger terms, larger A~, a worse-conditioned
// operator) gets a looser bound, an easy one a tighter.
//
// The bound is componentwise (entry by entry; Skeel-type), which keeps it meaningful for
// badly scaled problems such as the RLV, whose T_i span many orders of magnitude: a
// normwise bound is set by the largest entries and says little about the small ones that
// u reads. Error model (Higham's gamma_n, verify/tests/support/tolerance.hpp), per path,
// first order in u; both paths share T0, A~, M1, M2, G0 and R^-1 bit for bit (same code),
// so only the recursion's roundings enter:
//  * forming W_i: every entry is a sum of at most q_i = 3i products each of at most two
//    n-term inner products (T_{i-1} A~, T_j M T_k): |dW_i| <= (2n + 3i) u |S_i|, with the
//    magnitude matrix |S_i| = |T_{i-1}||A~| + |A~|^T|T_{i-1}| + sum |T_j||M1||T_{i-1-j}|
//    + sum |T_j||M2||T_{i-2-j}| + sum |T_j||G0||T_{i-j}|  (the sums of Eqs. 12-14);
//  * errors E_j of T_j, j < i, carried into W_i (W_i is linear in each T_j, Eqs. 12-14):
//    |E_{i-1}||A~| + |A~|^T|E_{i-1}| + sum (|E_j||M1||T_{i-1-j}| + |T_j||M1||E_{i-1-j}|) + ...;
//  * the solve: vech(T_i) = H vech(eps_i W_i), H = L_h^-1, is linear, so a perturbation
//    dW of W_i moves vech(T_i) by at most |H| vech(|eps_i| |dW|);
//  * the operator product itself (H, or its column / row blocks, or the precomposed
//    L_h^-1(:, J_c) M of the structured first term: two stages of at most nv-term
//    products): |delta t| <= (2 nv + 1) u |H| vech(|eps_i| |S_i|);
//  * P = T0 + ... + TK: K additions, |delta P| <= K u sum |T_i|; lambda = sum T_i x:
//    (K + 1) n terms per entry at most (costate-rows path), (K + 1) n u sum |T_i| |x|.
// So E_0 = 0 and E_i = unvech(|H| vech(|eps_i| (carried_i + (2n + 3i) u |S_i|)))
//                     + (2 nv + 1) u unvech(|H| vech(|eps_i| |S_i|)),
// and |P_a - P_b| <= E_a + E_b + 2 K u sum |T_i| entrywise, with E = sum_i E_i per path.
// When the second path solves with LyapunovMethod::Schur (Bartels-Stewart, no L_h^-1),
// its own solve error is normwise only: ||L^-1||_{F->F} times the Bartels-Stewart
// residual 10 n eps (2 ||Acl||_F ||T_i||_F + ||eps_i W_i||_F) (Higham 16.2; k = 10 n as
// measured in lyapunov_spec.cpp), added to every entry, instead of the product term.
// This is a worst-case bound (every rounding at its maximum, aligned, no cancellation),
// so observed differences are typically 1e-3..1e-1 of it (the tests record the ratio).
#pragma once

#include <Eigen/Core>
#include <Eigen/SVD>

#include <cmath>
#include <vector>

#include "thetad/lyapunov_operator.hpp"
#include "thetad/theta_d.hpp"
#include "tolerance.hpp"

namespace thetad::test {

/// The inverse of the Lyapunov operator as the bound needs it, computed once per controller.
struct LyapunovInverseNorms {
  double ell = 0.0;        ///< ||L^-1||_{F->F} on symmetric matrices = ||D L_h^-1 D^-1||_2 (exact)
  Eigen::MatrixXd abs_h;   ///< |L_h^-1| (entrywise), acting on vech
};

template <int N>
LyapunovInverseNorms lyapunov_inverse_norms(const LyapunovOperator<N>& L) {
  const Eigen::Index n = L.size();
  const Eigen::MatrixXd H = L.inverse_matrix();
  // D = diag(1 on diagonal vech entries, sqrt 2 off them): ||T||_F = ||D vech(T)||_2
  Eigen::VectorXd d(H.rows());
  for (Eigen::Index j = 0; j < n; ++j)
    for (Eigen::Index i = 0; i <= j; ++i) d(LyapunovOperator<N>::index(i, j)) = i == j ? 1.0 : std::sqrt(2.0);
  LyapunovInverseNorms r;
  r.ell = Eigen::JacobiSVD<Eigen::MatrixXd>(d.asDiagonal() * H * d.cwiseInverse().asDiagonal()).singularValues()(0);
  r.abs_h = H.cwiseAbs();
  return r;
}

/// What series_difference_bound returns (all entrywise bounds are >= 0).
struct SeriesDifferenceBound {
  Eigen::MatrixXd P_entry;     ///< entrywise bound on |P_a - P_b|
  double P = 0.0;              ///< ||P_entry||_F: bound on ||P_a - P_b||_F
  Eigen::VectorXd lambda_entry;///< entrywise bound on |lambda_a - lambda_b|, lambda = P x
  Eigen::VectorXd abs_lambda;  ///< sum_i |T_i| |x|: the magnitude of lambda's terms
};

/// The bound of the file comment for a controller that has just run gain(x, t) on the
/// general path (its T(i) are the computed terms; first order, they stand for the exact
/// ones). F, B are the model's F(x, t), B(x, t); B is unused for ScheduledG (M1 = M2 = 0).
/// other: how the second evaluation solves its Lyapunov equations (see the file comment).
template <class Controller, class StateMatrix, class InputMatrix, class StateVector>
SeriesDifferenceBound series_difference_bound(const Controller& c, const LyapunovInverseNorms& ln,
                                              const StateMatrix& F, const InputMatrix& B,
                                              const StateVector& x, double t,
                                              LyapunovMethod other = LyapunovMethod::DenseInverse) {
  using Eigen::MatrixXd;
  using Eigen::VectorXd;
  using tol::kUnitRoundoff;
  const auto& d = c.design();
  const int K = c.terms();
  const Eigen::Index n = F.rows();
  const double nv = static_cast<double>(n * (n + 1) / 2);
  const MatrixXd At = MatrixXd(F) - MatrixXd(d.A0);
  MatrixXd M1 = MatrixXd::Zero(n, n), M2 = MatrixXd::Zero(n, n);
  if (d.input_form == InputForm::ConstantR) {
    const MatrixXd gt = MatrixXd(B) - MatrixXd(d.g0);
    const MatrixXd Rinv = MatrixXd(d.R).inverse();
    M1 = MatrixXd(d.g0) * Rinv * gt.transpose();
    M1 += M1.transpose().eval();
    M2 = gt * Rinv * gt.transpose();
  }
  const MatrixXd aA = At.cwiseAbs(), aM1 = M1.cwiseAbs(), aM2 = M2.cwiseAbs(), aG = MatrixXd(c.G0()).cwiseAbs();
  const double acl_norm = MatrixXd(c.closed_loop_matrix()).norm();
  std::vector<MatrixXd> absT;
  for (int i = 0; i <= K; ++i) absT.push_back(MatrixXd(c.T(i)).cwiseAbs());
  auto AT = [&absT](int j) -> const MatrixXd& { return absT[static_cast<std::size_t>(j)]; };
  auto vech = [n](const MatrixXd& m) {
    VectorXd v(n * (n + 1) / 2);
    for (Eigen::Index j = 0; j < n; ++j)
      for (Eigen::Index i = 0; i <= j; ++i) v(LyapunovOperator<>::index(i, j)) = m(i, j);
    return v;
  };
  auto unvech = [n](const VectorXd& v) {
    MatrixXd m(n, n);
    for (Eigen::Index j = 0; j < n; ++j)
      for (Eigen::Index i = 0; i <= j; ++i) m(i, j) = m(j, i) = v(LyapunovOperator<>::index(i, j));
    return m;
  };
  // Entrywise sum of the products of the recursion with |T_j| replaced by X(j) in one slot
  // at a time (carried errors) -- or, with X = |T|, the magnitudes |S_i| (each product once).
  auto products = [&](int i, auto&& X, bool carried) {
    MatrixXd S = X(i - 1) * aA;
    S += S.transpose().eval();
    auto pair = [&](const MatrixXd& m, int j, int k) {
      return carried ? MatrixXd(X(j) * m * AT(k) + AT(j) * m * X(k)) : MatrixXd(AT(j) * m * AT(k));
    };
    for (int j = 0; j <= i - 1; ++j) S += pair(aM1, j, i - 1 - j);
    for (int j = 0; j <= i - 2; ++j) S += pair(aM2, j, i - 2 - j);
    for (int j = 1; j <= i - 1; ++j) S += pair(aG, j, i - j);
    return S;
  };
  // E: this (dense-inverse) path; Fo: the other one (equal to E when it is dense too)
  std::vector<MatrixXd> E(static_cast<std::size_t>(K) + 1, MatrixXd::Zero(n, n)), Fo = E;  // E_0 = 0: T0 shared
  MatrixXd sumE = MatrixXd::Zero(n, n), sumF = sumE;
  for (int i = 1; i <= K; ++i) {
    const auto ui = static_cast<std::size_t>(i);
    const double eps_i = std::abs(c.epsilon(i, t));
    const MatrixXd S = products(i, AT, false);
    const MatrixXd w_round = (2.0 * static_cast<double>(n) + 3.0 * i) * kUnitRoundoff * S;
    const MatrixXd matvec = (2.0 * nv + 1.0) * kUnitRoundoff * unvech(ln.abs_h * vech(eps_i * S));
    auto Eat = [&E](int j) -> const MatrixXd& { return E[static_cast<std::size_t>(j)]; };
    E[ui] = unvech(ln.abs_h * vech(eps_i * (products(i, Eat, true) + w_round))) + matvec;
    if (other == LyapunovMethod::Schur) {
      auto Fat = [&Fo](int j) -> const MatrixXd& { return Fo[static_cast<std::size_t>(j)]; };
      const double bs = ln.ell * 10.0 * static_cast<double>(n) * tol::kEps *
                        (2.0 * acl_norm * MatrixXd(c.T(i)).norm() + eps_i * S.norm());
      Fo[ui] = unvech(ln.abs_h * vech(eps_i * (products(i, Fat, true) + w_round))) + MatrixXd::Constant(n, n, bs);
    } else {
      Fo[ui] = E[ui];
    }
    sumE += E[ui];
    sumF += Fo[ui];
  }
  MatrixXd sumAbsT = MatrixXd::Zero(n, n);
  for (int i = 0; i <= K; ++i) sumAbsT += AT(i);
  SeriesDifferenceBound r;
  r.P_entry = sumE + sumF + 2.0 * K * kUnitRoundoff * sumAbsT;
  r.P = r.P_entry.norm();
  const VectorXd ax = VectorXd(x).cwiseAbs();
  r.abs_lambda = sumAbsT * ax;
  r.lambda_entry = (sumE + sumF) * ax + 2.0 * (K + 1.0) * static_cast<double>(n) * kUnitRoundoff * r.abs_lambda;
  return r;
}

}  // namespace thetad::test
