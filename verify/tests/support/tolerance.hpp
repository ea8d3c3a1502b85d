// verify/tests/support/tolerance.hpp -- test tolerances derived from the numbers compared
// (namespace thetad::test::tol), not from one machine's output. Header-only, no test
// framework dependency (gtest tests and Catch2 specs both use it).
//
//   const double b = tol::bound(2 * n, A.norm() * X.norm());   // k eps scale
//   EXPECT_LE(diff, b) << "k = 2n: two n-term inner products per entry";
//   tol::RatioTracker worst("structured vs general P");
//   worst.add(diff, b);   ...   std::cout << worst.summary() << "\n";
//
// Conventions (Higham, "Accuracy and Stability of Numerical Algorithms", 2nd ed., Ch. 2-3):
// eps = 2^-52 is the spacing of doubles at 1, u = eps / 2 the unit roundoff, so one
// rounding perturbs a result by a factor (1 + d), |d| <= u. An n-term inner product (and
// so an entry of a matrix product with inner dimension n) has
// |fl(x^T y) - x^T y| <= gamma(n) |x|^T |y|, gamma(n) = n u / (1 - n u); in Frobenius norm
// ||fl(AB) - AB||_F <= gamma(n) || |A| |B| ||_F <= gamma(n) ||A||_F ||B||_F.
// A tolerance is then k eps scale with k counted from the operations and scale the size
// of the operands (norms, or magnitudes such as | |A| |B| |), times a condition number
// where the compared quantity is a solution of a linear problem. Where no a-priori count
// is practical, a test says so and uses a measured worst case on both BLAS/LAPACK
// backends (reference, OpenBLAS) times a stated margin.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <string>
#include <utility>

namespace thetad::test::tol {

/// Machine epsilon of double, 2^-52 ~ 2.2e-16.
inline constexpr double kEps = std::numeric_limits<double>::epsilon();
/// Unit roundoff u = eps / 2: |fl(a op b) - (a op b)| <= u |a op b|.
inline constexpr double kUnitRoundoff = kEps / 2.0;

/// The tolerance k * eps * scale: at most k roundings, each of relative size eps, of a
/// quantity of size `scale` (a norm, a magnitude, or norm x condition number). The caller
/// states and justifies k next to the assertion. k >= 0 and scale >= 0.
[[nodiscard]] constexpr double bound(double k, double scale) noexcept { return k * kEps * scale; }

/// Higham's gamma_n = n u / (1 - n u) (n u < 1): the relative rounding bound of an
/// n-term sum or inner product, |fl(x^T y) - x^T y| <= gamma(n) |x|^T |y|.
[[nodiscard]] constexpr double gamma(double n) noexcept {
  return n * kUnitRoundoff / (1.0 - n * kUnitRoundoff);
}

/// Format a double for a report line ("3.1e-02").
inline std::string fmt(double v) {
  std::ostringstream os;
  os.precision(2);
  os << std::scientific << v;
  return os.str();
}

/// Records diff / bound over the draws of a test and reports the worst (largest) ratio:
/// it must stay below 1 (the bound holds) and should not be tiny (a bound orders of
/// magnitude too loose checks nothing). A draw with diff == 0 (bitwise-equal results)
/// contributes ratio 0.
class RatioTracker {
 public:
  explicit RatioTracker(std::string name) : name_(std::move(name)) {}

  /// Records one comparison. Returns diff <= bound (false also for a non-finite diff or
  /// a non-positive / non-finite bound, which is recorded as ratio +inf).
  bool add(double diff, double bound) noexcept {
    ++count_;
    double ratio = std::numeric_limits<double>::infinity();
    if (std::isfinite(diff) && std::isfinite(bound) && bound > 0.0) ratio = diff / bound;
    if (ratio > worst_ || count_ == 1) {
      worst_ = ratio;
      worst_diff_ = diff;
      worst_bound_ = bound;
    }
    return ratio <= 1.0;
  }
  /// Also keeps the largest ratio of another tracker (e.g. one per instance, merged).
  void merge(const RatioTracker& other) noexcept {
    if (other.count_ == 0) return;
    if (other.worst_ > worst_ || count_ == 0) {
      worst_ = other.worst_;
      worst_diff_ = other.worst_diff_;
      worst_bound_ = other.worst_bound_;
    }
    count_ += other.count_;
  }

  [[nodiscard]] double worst() const noexcept { return worst_; }
  [[nodiscard]] long count() const noexcept { return count_; }
  [[nodiscard]] const std::string& name() const noexcept { return name_; }
  /// "<name>: worst diff/bound = 3.1e-02 (diff 1.2e-13, bound 3.9e-12) over 120 draws"
  [[nodiscard]] std::string summary() const {
    return name_ + ": worst diff/bound = " + fmt(worst_) + " (diff " + fmt(worst_diff_) +
           ", bound " + fmt(worst_bound_) + ") over " + std::to_string(count_) + " draws";
  }

 private:
  std::string name_;
  long count_ = 0;
  double worst_ = 0.0, worst_diff_ = 0.0, worst_bound_ = 0.0;
};

}  // namespace thetad::test::tol
