// Shared body of the random-system agreement tests (dynamic-size solvers, n = 2..20).
#pragma once

#include <gtest/gtest.h>

#include <Eigen/Dense>

#include <random>

#include "thetad/care.hpp"
#include "thetad/reference/bartels_stewart.hpp"
#include "thetad/reference/care_sign.hpp"
#include "thetad/reference/newton_kleinman.hpp"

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

// Agreement tolerance of the issue: 1e-8 relative to the Schur-method X.
inline constexpr double kAgreement = 1e-8;
inline constexpr int kSeedsPerSize = 5;

inline void check_sign_agrees_with_schur(int N) {
  thetad::CareSolver<> schur(N);
  thetad::reference::SignCareSolver<> sign(N);
  for (int s = 0; s < kSeedsPerSize; ++s) {
    const RandomCare d(N, 1000u * static_cast<unsigned>(N) + static_cast<unsigned>(s));
    const auto& ref = schur.solve_g(d.A, d.G, d.Q);
    ASSERT_TRUE(ref.ok()) << "n=" << N << " seed " << s;
    const auto& r = sign.solve_g(d.A, d.G, d.Q);
    ASSERT_TRUE(r.ok()) << "n=" << N << " seed " << s << ": " << thetad::reference::to_string(r.status);
    EXPECT_LE(relative_difference(r.X, ref.X), kAgreement) << "n=" << N << " seed " << s;
    EXPECT_LE(r.relative_residual, 1e-12) << "n=" << N << " seed " << s;
    EXPECT_EQ((r.X - r.X.transpose()).norm(), 0.0);
  }
}

inline void check_newton_kleinman_agrees_with_schur(int N) {
  thetad::CareSolver<> schur(N);
  thetad::reference::NewtonKleinmanSolver<> nk(N);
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
    const auto& r = nk.solve_g(d.A, d.G, d.Q);
    ASSERT_TRUE(r.ok()) << "n=" << N << " seed " << s;
    EXPECT_EQ(r.source, thetad::reference::NewtonKleinmanSource::NewtonKleinman) << "n=" << N << " seed " << s;
    EXPECT_LE(relative_difference(r.X, Xref), kAgreement) << "n=" << N << " seed " << s;
    EXPECT_LE(r.relative_residual, 1e-12);
  }
}

inline void check_bartels_stewart_residual(int N) {
  thetad::reference::BartelsStewartSolver<> bs(N);
  for (int s = 0; s < kSeedsPerSize; ++s) {
    const RandomCare d(N, 3000u * static_cast<unsigned>(N) + static_cast<unsigned>(s));
    // Shift A to be Hurwitz with margin 0.5 so the operator is well conditioned.
    const double shift = d.A.eigenvalues().real().maxCoeff() + 0.5;
    const Eigen::MatrixXd A = d.A - shift * Eigen::MatrixXd::Identity(N, N);
    ASSERT_TRUE(bs.factor(A));
    EXPECT_TRUE(bs.hurwitz());
    EXPECT_NEAR(bs.max_real_part(), -0.5, 1e-9);
    Eigen::MatrixXd X(N, N);
    ASSERT_TRUE(bs.solve(d.Q, X));
    const double res = (A.transpose() * X + X * A - d.Q).norm() /
                       (2.0 * A.norm() * X.norm() + d.Q.norm());
    EXPECT_LE(res, 1e-14) << "n=" << N << " seed " << s;
  }
}

}  // namespace thetad::test
