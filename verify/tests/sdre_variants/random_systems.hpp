// Shared body of the random-system agreement tests (dynamic-size solvers, n = 2..20).
#pragma once

#include <gtest/gtest.h>

#include <Eigen/Dense>

#include <iostream>
#include <random>

#include "../care/care_condition.hpp"
#include "thetad/care.hpp"
#include "thetad/reference/bartels_stewart.hpp"
#include "thetad/reference/care_sign.hpp"
#include "thetad/reference/newton_kleinman.hpp"
#include "tolerance.hpp"

namespace thetad::test {

/// Seeded random stabilizable and detectable CARE data of size n: A with standard-normal
/// entries (generically some eigenvalues unstable), B n×m (m = ceil(n/3)) standard normal
/// (generically controllable), G = B Bᵀ, Q = C Cᵀ + 0.1 I with C standard normal.
struct RandomCare {
  Eigen::MatrixXd A, G, Q;
  RandomCare(int n, unsigned seed) {
    std::mt19937_64 rng(seed);
    std::normal_distribution<double> nd;
    const int m = (n + 2) / 3;
    A = Eigen::MatrixXd::NullaryExpr(n, n, [&] { return nd(rng); });
    const Eigen::MatrixXd B = Eigen::MatrixXd::NullaryExpr(n, m, [&] { return nd(rng); });
    const Eigen::MatrixXd C = Eigen::MatrixXd::NullaryExpr(n, n, [&] { return nd(rng); });
    G = B * B.transpose();
    Q = C * C.transpose() + 0.1 * Eigen::MatrixXd::Identity(n, n);
  }
};

template <class MatA, class MatB>
double relative_difference(const MatA& X, const MatB& Xref) {
  return (X - Xref).norm() / Xref.norm();
}

// Agreement bound between two CARE algorithms on one draw, from its conditioning: each
// of two backward-stable solvers (backward error ~ n eps) is within n eps kappa of the
// exact X to first order (care_condition.hpp), so they are within 2 n eps kappa; k = 4n
// leaves 2x for the first-order estimate of kappa. A harder draw (larger kappa) gets a
// looser bound. The fixed 1e-8 stays as an upper cap on what counts as agreement.
inline double agreement_bound(int n, double kappa) {
  return std::min(1e-8, thetad::test::tol::bound(4.0 * n, kappa));
}
// Relative residual of a backward-stable solution: <= ||Om|| ||dX|| / (2 ||A|| ||X||)
// <= n eps kappa to first order (see care_spec.cpp, badly scaled cases); k = n.
inline double residual_bound(int n, double kappa) { return thetad::test::tol::bound(n, kappa); }
inline constexpr int kSeedsPerSize = 5;

inline void check_sign_agrees_with_schur(int N) {
  thetad::CareSolver<> schur(N);
  thetad::reference::SignCareSolver<> sign(N);
  thetad::test::tol::RatioTracker diff("sign vs Schur, n=" + std::to_string(N)),
      res("sign residual, n=" + std::to_string(N));
  for (int s = 0; s < kSeedsPerSize; ++s) {
    const RandomCare d(N, 1000u * static_cast<unsigned>(N) + static_cast<unsigned>(s));
    const auto& ref = schur.solve_g(d.A, d.G, d.Q);
    ASSERT_TRUE(ref.ok()) << "n=" << N << " seed " << s;
    const Eigen::MatrixXd Xref = ref.X;
    const double kappa = thetad::test::care_condition(d.A, d.G, d.Q, Xref);
    const auto& r = sign.solve_g(d.A, d.G, d.Q);
    ASSERT_TRUE(r.ok()) << "n=" << N << " seed " << s << ": " << thetad::reference::to_string(r.status);
    EXPECT_TRUE(diff.add(relative_difference(r.X, Xref), agreement_bound(N, kappa)))
        << "n=" << N << " seed " << s << " kappa " << kappa;
    EXPECT_TRUE(res.add(r.relative_residual, residual_bound(N, kappa)))
        << "n=" << N << " seed " << s << " kappa " << kappa;
    EXPECT_EQ((r.X - r.X.transpose()).norm(), 0.0);  // symmetrized exactly
  }
  std::cout << diff.summary() << "; " << res.summary() << "\n";
}

inline void check_newton_kleinman_agrees_with_schur(int N) {
  thetad::CareSolver<> schur(N);
  thetad::reference::NewtonKleinmanSolver<> nk(N);
  thetad::test::tol::RatioTracker diff("Newton-Kleinman vs Schur, n=" + std::to_string(N)),
      res("Newton-Kleinman residual, n=" + std::to_string(N));
  std::mt19937_64 rng(77u + static_cast<unsigned>(N));
  std::normal_distribution<double> nd;
  for (int s = 0; s < kSeedsPerSize; ++s) {
    const RandomCare d(N, 2000u * static_cast<unsigned>(N) + static_cast<unsigned>(s));
    const auto& ref = schur.solve_g(d.A, d.G, d.Q);
    ASSERT_TRUE(ref.ok());
    const Eigen::MatrixXd Xref = ref.X;
    // Warm start a small symmetric perturbation of the solution (a "previous cycle").
    Eigen::MatrixXd E = Eigen::MatrixXd::NullaryExpr(N, N, [&] { return nd(rng); });
    E = (0.5 * (E + E.transpose())).eval();
    nk.set_warm_start(Xref + 1e-3 * Xref.norm() / E.norm() * E);
    const double kappa = thetad::test::care_condition(d.A, d.G, d.Q, Xref);
    const auto& r = nk.solve_g(d.A, d.G, d.Q);
    ASSERT_TRUE(r.ok()) << "n=" << N << " seed " << s;
    EXPECT_EQ(r.source, thetad::reference::NewtonKleinmanSource::NewtonKleinman) << "n=" << N << " seed " << s;
    EXPECT_TRUE(diff.add(relative_difference(r.X, Xref), agreement_bound(N, kappa)))
        << "n=" << N << " seed " << s << " kappa " << kappa;
    EXPECT_TRUE(res.add(r.relative_residual, residual_bound(N, kappa)))
        << "n=" << N << " seed " << s << " kappa " << kappa;
  }
  std::cout << diff.summary() << "; " << res.summary() << "\n";
}

inline void check_bartels_stewart_residual(int N) {
  thetad::reference::BartelsStewartSolver<> bs(N);
  thetad::test::tol::RatioTracker eig("Bartels-Stewart max Re lambda, n=" + std::to_string(N)),
      res("Bartels-Stewart residual, n=" + std::to_string(N));
  for (int s = 0; s < kSeedsPerSize; ++s) {
    const RandomCare d(N, 3000u * static_cast<unsigned>(N) + static_cast<unsigned>(s));
    // Shift A to be Hurwitz with margin 0.5 so the operator is well conditioned.
    const double shift = d.A.eigenvalues().real().maxCoeff() + 0.5;
    const Eigen::MatrixXd A = d.A - shift * Eigen::MatrixXd::Identity(N, N);
    ASSERT_TRUE(bs.factor(A));
    EXPECT_TRUE(bs.hurwitz());
    // The rightmost eigenvalue of A moves by <= ||E|| / s_i (E ~ n eps ||A|| backward
    // error of the QR algorithm -- here two: Eigen's for the shift, the solver's --, s_i
    // its reciprocal condition number, no a-priori bound for a random A): measured worst
    // |error| = 0.59 n eps ||A||_F on both backends (printed below), k = 4n: 7x margin.
    const double eig_bound = thetad::test::tol::bound(4.0 * N, A.norm());
    EXPECT_TRUE(eig.add(std::abs(bs.max_real_part() + 0.5), eig_bound)) << "n=" << N << " seed " << s;
    Eigen::MatrixXd X(N, N);
    ASSERT_TRUE(bs.solve(d.Q, X));
    const double r = (A.transpose() * X + X * A - d.Q).norm() /
                     (2.0 * A.norm() * X.norm() + d.Q.norm());
    // Bartels-Stewart is backward stable for the Lyapunov equation in the residual sense
    // (Higham, Sec. 16.2): relative residual <= c n eps; k = 2n (Schur form, two
    // congruences and the triangular solve each add ~ n eps relative).
    EXPECT_TRUE(res.add(r, thetad::test::tol::bound(2.0 * N, 1.0))) << "n=" << N << " seed " << s;
  }
  std::cout << eig.summary() << "; " << res.summary() << "\n";
}

}  // namespace thetad::test
