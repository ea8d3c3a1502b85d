// core/src/care.cpp -- non-template parts of thetad/care.hpp: status names, option and
// input validation (docs/design.md §11), G = B R^-1 B^T. (The CareSolver-only LAPACK wrappers
// declared in care.hpp are defined in core/src/lapack.cpp with the others.)
// GCC 12 reports false -Wmaybe-uninitialized inside Eigen 3.4 (triangular/selfadjoint
// matrix-vector kernels of its eigen solvers) at -O2 with sanitizers; not our code.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif

#include "thetad/care.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include <sstream>
#include <string>

namespace thetad {

const char* to_string(CareStatus status) noexcept {
  switch (status) {
    case CareStatus::Ok: return "Ok";
    case CareStatus::NonFiniteInput: return "NonFiniteInput";
    case CareStatus::SchurFailed: return "SchurFailed";
    case CareStatus::NoStabilizingSolution: return "NoStabilizingSolution";
    case CareStatus::SingularU11: return "SingularU11";
    case CareStatus::DimensionMismatch: return "DimensionMismatch";
  }
  return "Unknown";
}

namespace {

constexpr double kEps = std::numeric_limits<double>::epsilon();

void check_tolerance(const char* name, double value) {
  if (!(std::isfinite(value) && value >= 0.0 && value < 1.0)) {
    std::ostringstream os;
    os << name << " must be finite and in [0, 1), got " << value;
    throw std::invalid_argument(os.str());
  }
}

[[noreturn]] void raise(const std::string& fn, const std::string& what) {
  throw std::invalid_argument(fn + ": " + what);
}

std::string dims(const Eigen::Ref<const Eigen::MatrixXd>& M) {
  return std::to_string(M.rows()) + "x" + std::to_string(M.cols());
}

void check_finite(const std::string& fn, const char* name,
                  const Eigen::Ref<const Eigen::MatrixXd>& M) {
  for (Eigen::Index j = 0; j < M.cols(); ++j)
    for (Eigen::Index i = 0; i < M.rows(); ++i)
      if (!std::isfinite(M(i, j))) {
        std::ostringstream os;
        os << name << " must have finite entries, but " << name << "(" << i << "," << j
           << ") = " << M(i, j);
        raise(fn, os.str());
      }
}

// Symmetric within 100 eps relative (products that should be symmetric are typically off
// by a few n eps; an input asymmetric beyond that is a modelling error).
void check_symmetric(const std::string& fn, const char* name,
                     const Eigen::Ref<const Eigen::MatrixXd>& M) {
  const double asym = (M - M.transpose()).norm();
  if (asym > 1e2 * kEps * M.norm()) {
    std::ostringstream os;
    os << name << " must be symmetric, but ||" << name << " - " << name
       << "^T||_F / ||" << name << "||_F = " << asym / M.norm();
    raise(fn, os.str());
  }
}

// Eigenvalues of the symmetric part (M is already known to be symmetric to 100 eps).
Eigen::VectorXd sym_eigenvalues(const Eigen::Ref<const Eigen::MatrixXd>& M) {
  const Eigen::MatrixXd S = 0.5 * (M + M.transpose());
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(S, Eigen::EigenvaluesOnly);
  return es.eigenvalues();
}

// PSD within 100 n eps ||M||_2: the eigenvalues of a symmetric matrix are computed with
// absolute error ~ n eps ||M||_2, so a zero eigenvalue may come out slightly negative.
void check_psd(const std::string& fn, const char* name,
               const Eigen::Ref<const Eigen::MatrixXd>& M) {
  if (M.size() == 0) return;
  const Eigen::VectorXd ev = sym_eigenvalues(M);
  const double scale = ev.cwiseAbs().maxCoeff();
  const double tol = 1e2 * static_cast<double>(M.rows()) * kEps * scale;
  if (ev.minCoeff() < -tol) {
    std::ostringstream os;
    os << name << " must be positive semidefinite, but its smallest eigenvalue is "
       << ev.minCoeff();
    raise(fn, os.str());
  }
}

// PD with lambda_min > 100 m eps lambda_max: below that R^-1 is numerically meaningless.
void check_pd(const std::string& fn, const char* name,
              const Eigen::Ref<const Eigen::MatrixXd>& M) {
  const Eigen::VectorXd ev = sym_eigenvalues(M);
  const double tol = 1e2 * static_cast<double>(M.rows()) * kEps * ev.cwiseAbs().maxCoeff();
  if (!(ev.minCoeff() > tol)) {
    std::ostringstream os;
    os << name << " must be positive definite, but its smallest eigenvalue is "
       << ev.minCoeff() << " (largest " << ev.maxCoeff() << ")";
    raise(fn, os.str());
  }
}

void check_square_nonempty(const std::string& fn, const Eigen::Ref<const Eigen::MatrixXd>& A) {
  if (A.rows() != A.cols()) raise(fn, "A must be square, got " + dims(A));
  if (A.rows() == 0) raise(fn, "A must be non-empty, got 0x0");
}

void check_n_by_n(const std::string& fn, const char* name, Eigen::Index n,
                  const Eigen::Ref<const Eigen::MatrixXd>& M) {
  if (M.rows() != n || M.cols() != n)
    raise(fn, std::string(name) + " must be " + std::to_string(n) + "x" + std::to_string(n) +
                  " (the size of A), got " + dims(M));
}

}  // namespace

void CareOptions::validate() const {
  check_tolerance("CareOptions::imag_axis_tol", imag_axis_tol);
  check_tolerance("CareOptions::rcond_min", rcond_min);
  if (refinement_steps < 0 || refinement_steps > 8)
    throw std::invalid_argument("CareOptions::refinement_steps must be in [0, 8], got " +
                                std::to_string(refinement_steps));
}

namespace detail {

void validate_care_input(const Eigen::Ref<const Eigen::MatrixXd>& A,
                         const Eigen::Ref<const Eigen::MatrixXd>& B,
                         const Eigen::Ref<const Eigen::MatrixXd>& Q,
                         const Eigen::Ref<const Eigen::MatrixXd>& R) {
  const std::string fn = "solve_care";
  check_square_nonempty(fn, A);
  const Eigen::Index n = A.rows();
  if (B.rows() != n)
    raise(fn, "B must have " + std::to_string(n) + " rows (the size of A), got " + dims(B));
  if (B.cols() == 0) raise(fn, "B must have at least one column, got " + dims(B));
  check_n_by_n(fn, "Q", n, Q);
  const Eigen::Index m = B.cols();
  if (R.rows() != m || R.cols() != m)
    raise(fn, "R must be " + std::to_string(m) + "x" + std::to_string(m) +
                  " (B has " + std::to_string(m) + " columns), got " + dims(R));
  check_finite(fn, "A", A);
  check_finite(fn, "B", B);
  check_finite(fn, "Q", Q);
  check_finite(fn, "R", R);
  check_symmetric(fn, "Q", Q);
  check_symmetric(fn, "R", R);
  check_psd(fn, "Q", Q);
  check_pd(fn, "R", R);
}

void validate_care_g_input(const Eigen::Ref<const Eigen::MatrixXd>& A,
                           const Eigen::Ref<const Eigen::MatrixXd>& G,
                           const Eigen::Ref<const Eigen::MatrixXd>& Q) {
  const std::string fn = "solve_care_g";
  check_square_nonempty(fn, A);
  const Eigen::Index n = A.rows();
  check_n_by_n(fn, "G", n, G);
  check_n_by_n(fn, "Q", n, Q);
  check_finite(fn, "A", A);
  check_finite(fn, "G", G);
  check_finite(fn, "Q", Q);
  check_symmetric(fn, "G", G);
  check_symmetric(fn, "Q", Q);
  check_psd(fn, "G", G);
  check_psd(fn, "Q", Q);
}

void form_g(const Eigen::Ref<const Eigen::MatrixXd>& B, const Eigen::Ref<const Eigen::MatrixXd>& R,
            Eigen::Ref<Eigen::MatrixXd> G) {
  // R = L L^T  =>  B R^-1 B^T = (L^-1 B^T)^T (L^-1 B^T): symmetric PSD by construction.
  const Eigen::MatrixXd Rs = 0.5 * (R + R.transpose());
  const Eigen::LLT<Eigen::MatrixXd> llt(Rs);
  const Eigen::MatrixXd Y = llt.matrixL().solve(B.transpose());
  G.noalias() = Y.transpose() * Y;
}

}  // namespace detail
template class CareSolver<Eigen::Dynamic>;  // extern in thetad/care.hpp
template class CareSolver<9>;

}  // namespace thetad
