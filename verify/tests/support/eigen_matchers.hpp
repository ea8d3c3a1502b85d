// verify/tests/support/eigen_matchers.hpp -- reusable Catch2 v2 matchers for Eigen
// matrices (namespace thetad::test). Use with REQUIRE_THAT / CHECK_THAT:
//
//   CHECK_THAT(X, IsApprox(X_exact, tol::bound(10 * n, kappa)));   // tolerance.hpp
//   CHECK_THAT(X, IsSymmetricPsd(tol::bound(2 * n, 1.0)));
//   CHECK_THAT(A - G * X, IsHurwitz());
//   CHECK_THAT(X, SolvesCare(A, G, Q, tol::bound(10 * n, 1.0 / rcond)));
//
// The matchers hold no tolerance of their own: the caller derives it from the numbers
// compared (k eps times norms / condition numbers, tolerance.hpp) and states k.
// Every matcher takes dynamic Eigen::MatrixXd (fixed-size arguments convert implicitly),
// computes its numbers in match() and reports them in describe(), so a failure message
// always shows the measured quantity next to the tolerance (norms, worst entry, smallest
// eigenvalue, ...). Non-finite input never matches. Header-only.
#pragma once

#include <catch2/catch.hpp>

#include <Eigen/Core>
#include <Eigen/Eigenvalues>

#include <cmath>
#include <complex>
#include <limits>
#include <sstream>
#include <string>

namespace thetad::test {

namespace detail {
inline std::string fmt(double v) {
  std::ostringstream os;
  os.precision(3);
  os << std::scientific << v;
  return os.str();
}
inline std::string dims(const Eigen::MatrixXd& M) {
  return std::to_string(M.rows()) + "x" + std::to_string(M.cols());
}
}  // namespace detail

/// IsApprox(expected, rel_tol): ||actual - expected||_F <= rel_tol * ||expected||_F
/// (absolute rel_tol when expected is zero). Fails on a size mismatch or non-finite
/// entries. The message reports both norms, the relative error and the worst entry
/// (index, actual, expected).
class IsApproxMatcher : public Catch::MatcherBase<Eigen::MatrixXd> {
 public:
  IsApproxMatcher(Eigen::MatrixXd expected, double rel_tol)
      : expected_(std::move(expected)), rel_tol_(rel_tol) {}

  bool match(const Eigen::MatrixXd& actual) const override {
    if (actual.rows() != expected_.rows() || actual.cols() != expected_.cols()) {
      detail_ = "size " + detail::dims(actual) + " differs from expected " +
                detail::dims(expected_);
      return false;
    }
    if (!actual.allFinite()) {
      detail_ = "actual has non-finite entries";
      return false;
    }
    const double enorm = expected_.norm();
    const double diff = (actual - expected_).norm();
    const double rel = enorm > 0.0 ? diff / enorm : diff;
    Eigen::Index i = 0, j = 0;
    if (actual.size() > 0) (actual - expected_).cwiseAbs().maxCoeff(&i, &j);
    std::ostringstream os;
    os << "||actual - expected||_F / ||expected||_F = " << detail::fmt(rel)
       << (rel_tol_ > 0.0 ? " = " + detail::fmt(rel / rel_tol_) + " x tolerance" : std::string())
       << " (||actual||_F = " << detail::fmt(actual.norm())
       << ", ||expected||_F = " << detail::fmt(enorm) << ")";
    if (actual.size() > 0)
      os << "; worst entry (" << i << "," << j << "): actual " << actual(i, j)
         << " vs expected " << expected_(i, j);
    detail_ = os.str();
    return rel <= rel_tol_;
  }

  std::string describe() const override {
    return "is approx. expected to relative tolerance " + detail::fmt(rel_tol_) + " -- " +
           detail_;
  }

 private:
  Eigen::MatrixXd expected_;
  double rel_tol_;
  mutable std::string detail_;
};

inline IsApproxMatcher IsApprox(const Eigen::MatrixXd& expected, double rel_tol) {
  return {expected, rel_tol};
}

/// IsSymmetricPsd(tol): ||X - X^T||_F <= tol * ||X||_F and
/// lambda_min((X + X^T)/2) >= -tol * max(|lambda|). Reports asymmetry and eigenvalue range.
class IsSymmetricPsdMatcher : public Catch::MatcherBase<Eigen::MatrixXd> {
 public:
  explicit IsSymmetricPsdMatcher(double tol) : tol_(tol) {}

  bool match(const Eigen::MatrixXd& X) const override {
    if (X.rows() != X.cols() || X.size() == 0 || !X.allFinite()) {
      detail_ = "not a finite non-empty square matrix (" + detail::dims(X) + ")";
      return false;
    }
    const double xnorm = X.norm();
    const double asym = xnorm > 0.0 ? (X - X.transpose()).norm() / xnorm : 0.0;
    const Eigen::MatrixXd S = 0.5 * (X + X.transpose());
    const Eigen::VectorXd ev = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(
                                   S, Eigen::EigenvaluesOnly)
                                   .eigenvalues();
    const double scale = ev.cwiseAbs().maxCoeff();
    detail_ = "||X - X^T||_F / ||X||_F = " + detail::fmt(asym) + ", eigenvalues in [" +
              detail::fmt(ev.minCoeff()) + ", " + detail::fmt(ev.maxCoeff()) + "]";
    return asym <= tol_ && ev.minCoeff() >= -tol_ * scale;
  }

  std::string describe() const override {
    return "is symmetric positive semidefinite to tolerance " + detail::fmt(tol_) + " -- " +
           detail_;
  }

 private:
  double tol_;
  mutable std::string detail_;
};

inline IsSymmetricPsdMatcher IsSymmetricPsd(double tol) { return IsSymmetricPsdMatcher(tol); }

/// IsHurwitz(margin = 0): every eigenvalue of the square matrix has Re(lambda) < -margin.
/// Reports the rightmost eigenvalue.
class IsHurwitzMatcher : public Catch::MatcherBase<Eigen::MatrixXd> {
 public:
  explicit IsHurwitzMatcher(double margin) : margin_(margin) {}

  bool match(const Eigen::MatrixXd& M) const override {
    if (M.rows() != M.cols() || M.size() == 0 || !M.allFinite()) {
      detail_ = "not a finite non-empty square matrix (" + detail::dims(M) + ")";
      return false;
    }
    const Eigen::VectorXcd ev = Eigen::EigenSolver<Eigen::MatrixXd>(M, false).eigenvalues();
    Eigen::Index k = 0;
    const double rightmost = ev.real().maxCoeff(&k);
    std::ostringstream os;
    os << "rightmost eigenvalue " << ev(k).real() << (ev(k).imag() < 0 ? " - " : " + ")
       << std::abs(ev(k).imag()) << "i";
    detail_ = os.str();
    return rightmost < -margin_;
  }

  std::string describe() const override {
    return "is Hurwitz with margin " + detail::fmt(margin_) + " -- " + detail_;
  }

 private:
  double margin_;
  mutable std::string detail_;
};

inline IsHurwitzMatcher IsHurwitz(double margin = 0.0) { return IsHurwitzMatcher(margin); }

/// AllInLeftHalfPlane(margin = 0) for a list of eigenvalues (e.g.
/// CareResult::closed_loop_eigenvalues): every Re(lambda) < -margin.
class AllInLeftHalfPlaneMatcher : public Catch::MatcherBase<Eigen::VectorXcd> {
 public:
  explicit AllInLeftHalfPlaneMatcher(double margin) : margin_(margin) {}

  bool match(const Eigen::VectorXcd& ev) const override {
    if (ev.size() == 0 || !ev.allFinite()) {
      detail_ = "empty or non-finite eigenvalue list";
      return false;
    }
    const double rightmost = ev.real().maxCoeff();
    detail_ = "largest real part " + detail::fmt(rightmost);
    return rightmost < -margin_;
  }

  std::string describe() const override {
    return "lies in Re < -" + detail::fmt(margin_) + " -- " + detail_;
  }

 private:
  double margin_;
  mutable std::string detail_;
};

inline AllInLeftHalfPlaneMatcher AllInLeftHalfPlane(double margin = 0.0) {
  return AllInLeftHalfPlaneMatcher(margin);
}

/// SolvesCare(A, G, Q, rel_tol): X is the stabilizing solution of
/// A^T X + X A - X G X + Q = 0 to relative residual rel_tol, i.e.
///   ||A^T X + X A - X G X + Q||_F / (2 ||A^T X||_F + ||X G X||_F + ||Q||_F) <= rel_tol,
///   ||X - X^T||_F <= rel_tol ||X||_F  and  A - G X Hurwitz.
/// Reports the relative residual, the asymmetry and the rightmost closed-loop eigenvalue.
class SolvesCareMatcher : public Catch::MatcherBase<Eigen::MatrixXd> {
 public:
  SolvesCareMatcher(Eigen::MatrixXd A, Eigen::MatrixXd G, Eigen::MatrixXd Q, double rel_tol)
      : A_(std::move(A)), G_(std::move(G)), Q_(std::move(Q)), rel_tol_(rel_tol) {}

  bool match(const Eigen::MatrixXd& X) const override {
    if (X.rows() != A_.rows() || X.cols() != A_.cols() || !X.allFinite()) {
      detail_ = "X is " + detail::dims(X) + (X.allFinite() ? "" : " with non-finite entries") +
                ", A is " + detail::dims(A_);
      return false;
    }
    const Eigen::MatrixXd AtX = A_.transpose() * X;
    const Eigen::MatrixXd XGX = X * G_ * X;
    const Eigen::MatrixXd Res = AtX + AtX.transpose() - XGX + Q_;
    const double denom = 2.0 * AtX.norm() + XGX.norm() + Q_.norm();
    const double rel = denom > 0.0 ? Res.norm() / denom : Res.norm();
    const double asym = X.norm() > 0.0 ? (X - X.transpose()).norm() / X.norm() : 0.0;
    const Eigen::MatrixXd Acl = A_ - G_ * X;
    const double rightmost =
        Eigen::EigenSolver<Eigen::MatrixXd>(Acl, false).eigenvalues().real().maxCoeff();
    detail_ = "relative residual " + detail::fmt(rel) + ", asymmetry " + detail::fmt(asym) +
              ", rightmost closed-loop eigenvalue real part " + detail::fmt(rightmost);
    return rel <= rel_tol_ && asym <= rel_tol_ && rightmost < 0.0;
  }

  std::string describe() const override {
    return "is the stabilizing CARE solution to relative residual " + detail::fmt(rel_tol_) +
           " -- " + detail_;
  }

 private:
  Eigen::MatrixXd A_, G_, Q_;
  double rel_tol_;
  mutable std::string detail_;
};

inline SolvesCareMatcher SolvesCare(const Eigen::MatrixXd& A, const Eigen::MatrixXd& G,
                                    const Eigen::MatrixXd& Q, double rel_tol) {
  return {A, G, Q, rel_tol};
}

/// SolvesLyapunov(A, W, rel_tol): T solves T A + A^T T = W (thetad's convention) with
///   ||T A + A^T T - W||_F / (2 ||T A||_F + ||W||_F) <= rel_tol and T symmetric to rel_tol.
class SolvesLyapunovMatcher : public Catch::MatcherBase<Eigen::MatrixXd> {
 public:
  SolvesLyapunovMatcher(Eigen::MatrixXd A, Eigen::MatrixXd W, double rel_tol)
      : A_(std::move(A)), W_(std::move(W)), rel_tol_(rel_tol) {}

  bool match(const Eigen::MatrixXd& T) const override {
    if (T.rows() != A_.rows() || T.cols() != A_.cols() || !T.allFinite()) {
      detail_ = "T is " + detail::dims(T) + (T.allFinite() ? "" : " with non-finite entries") +
                ", A is " + detail::dims(A_);
      return false;
    }
    const Eigen::MatrixXd TA = T * A_;
    const double denom = 2.0 * TA.norm() + W_.norm();
    const double rel = denom > 0.0 ? (TA + TA.transpose() - W_).norm() / denom : 0.0;
    const double asym = T.norm() > 0.0 ? (T - T.transpose()).norm() / T.norm() : 0.0;
    detail_ = "relative residual " + detail::fmt(rel) + ", asymmetry " + detail::fmt(asym);
    return rel <= rel_tol_ && asym <= rel_tol_;
  }

  std::string describe() const override {
    return "solves T A + A^T T = W to relative residual " + detail::fmt(rel_tol_) + " -- " +
           detail_;
  }

 private:
  Eigen::MatrixXd A_, W_;
  double rel_tol_;
  mutable std::string detail_;
};

inline SolvesLyapunovMatcher SolvesLyapunov(const Eigen::MatrixXd& A, const Eigen::MatrixXd& W,
                                            double rel_tol) {
  return {A, W, rel_tol};
}

}  // namespace thetad::test
