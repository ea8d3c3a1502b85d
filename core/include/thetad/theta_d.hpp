// thetad/theta_d.hpp -- the theta-D suboptimal nonlinear controller: design, synthesis,
// online law (Xin & Balakrishnan; Drake, Xin & Balakrishnan, JGCD 2004, Sec. II).
//
// System (SDC form, sdc_model.hpp): x' = F(x,t) x + B(x,t) u, cost 1/2 int x^T Q x + u^T R u.
// Design inputs (ThetaDDesign): Q >= 0, R > 0 (or the model's scheduled G), constant A0,
// g0 with (A0, g0) stabilizable, the number of correction terms K, and per term (k_i, a_i).
// Write A~ = F(x,t) - A0, g~ = B(x,t) - g0, G0 = g0 R^-1 g0^T, and
//   M1 = g0 R^-1 g~^T + g~ R^-1 g0^T,   M2 = g~ R^-1 g~^T          (theta cancels, Remark 1)
//
// Offline (constructor, "synthesize"):
//   T0 = CARE(A0, G0, Q):  T0 A0 + A0^T T0 - T0 G0 T0 + Q = 0               Eq. (11)
//   Acl = A0 - G0 T0 must be Hurwitz; L(T) = T Acl + Acl^T T is inverted once
//   (LyapunovOperator, "one matrix inverse").
// Online, per call, for i = 1..K                                      Eqs. (12)-(14), (18)-(20)
//   W_i = -(T_{i-1} A~ + A~^T T_{i-1}) + sum_{j=0}^{i-1} T_j M1 T_{i-1-j}
//         + sum_{j=0}^{i-2} T_j M2 T_{i-2-j} + sum_{j=1}^{i-1} T_j G0 T_{i-j}
//   T_i = L^-1( eps_i(t) W_i ),   eps_i(t) = 1 - k_i exp(-a_i t)            Eq. (20)
//   P(x,t) = T0 + T1 + ... + TK,  u = -R^-1 B(x,t)^T P(x,t) x               Eqs. (15), (33)-(34)
// The perturbation D_i of Eq. (18) makes the right-hand side of Eqs. (12)-(14) equal to
// eps_i times the undamped one (Eq. 19). NOTE: the paper's Eq. (38) prints D_i with a
// "+T A~ - A~^T T" sign pattern that contradicts Eqs. (16)-(18); this code implements
// the general pattern of Eqs. (16)-(20) (docs/design.md §3), not Eq. (38).
// With k_i = 0 the series is the perturbation expansion of the SDRE solution around A0,
// so ||P - P_SDRE|| = O(||A~, g~||^{K+1}) (verified in verify/tests/theta_d/).
//
// K = 0 is allowed and gives the fixed-gain LQR u = -R^-1 B(x,t)^T T0 x -- the
// "LQR with T0 only" baseline of docs/design.md §8 (what theta-D adds over a fixed gain).
//
// Cost per call, general (dense) path, n states, m inputs: K Lyapunov solves
// ((n(n+1)/2)^2 multiply-adds each) plus (1 + 2(i-1)) n^3 for term i (more with g~ != 0).
// Online path: noexcept, no heap allocation (all workspace is sized in the constructor),
// non-finite input -> ControlStatus.
//
// Structured path (ThetaDDesign::exploit_structure, default on; ThetaDStructure reports
// what synthesis found). Exactly the same recursion, skipping products with exact zeros:
//  (a) F block. If the model declares the block of F that may vary (rows r, columns c;
//      DeclaresFVariation, sdc_model.hpp) and A0 equals F outside it (checked once at
//      synthesis, F at x = 0, t = 0), then A~ = E_r A~(r,c) E_c^T, so
//      T_{i-1} A~ = T_{i-1}(:, r) A~(r, c) E_c^T (n |r| |c| multiply-adds instead of n^3)
//      and W_1 = -(T0 A~ + A~^T T0) is zero outside the rows/columns c: only the nc vech
//      entries touching c are nonzero, so T_1 = L_h^-1(:, J_c) w(J_c) (J_c those entries;
//      only when g~ = 0, since the g~ sums make W_1 dense).
//  (b) G0 support. s = the rows of G0 with a nonzero entry (exact zeros of G0 at
//      synthesis). G0 = E_s G0(s,s) E_s^T, so T_j G0 T_k = Z_j G0(s,s) Z_k^T, Z = T(:, s).
//  (c) Costate rows. In the ScheduledG form, G0 = B R^-1 B^T with R > 0, so row i of B is
//      zero iff G0_ii = 0 and u = -R^-1 B^T P x reads only (P x)(s). control() then forms
//      only the rows s of the last term: t(J_s) = L_h^-1(J_s, :) w (J_s the vech entries
//      touching s), or L_h^-1(J_s, J_c) w(J_c) when K = 1 and (a) applies; the entries of
//      the co-state outside s passed to the model are zero. gain() always forms the full P.
// The sub-blocks L_h^-1(:, J_c), L_h^-1(J_s, :), L_h^-1(J_s, J_c) are copied at synthesis
// into fixed-capacity storage (no heap for fixed N). For the RLV (r = 3..8, c = s = omega):
// K = 2 costs ~5.9 kflop per control() instead of ~15.0 kflop (bench/cycle/flop_model.hpp).
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "thetad/care.hpp"
#include "thetad/lyapunov.hpp"
#include "thetad/lyapunov_operator.hpp"
#include "thetad/sdc_model.hpp"

namespace thetad {

/// How the cost weight on u enters (see sdc_model.hpp).
enum class InputForm {
  ConstantR,   ///< R is the design's constant matrix; u = -R^-1 B(x,t)^T P x.
  ScheduledG,  ///< The model schedules R(t) so that B R^-1 B^T = model.G() is constant
               ///< (paper Sec. IV, the RLV); requires a ScheduledGModel. R, g0 unused.
};

/// Outcome of one online call of a controller (theta-D, LQR or SDRE).
/// When the status is not Ok the outputs are set to a documented safe value (each
/// controller says which); they are never left uninitialized or NaN.
enum class ControlStatus {
  Ok,               ///< u / P computed from the control law.
  NonFiniteInput,   ///< x or t has a NaN/Inf entry.
  NonFiniteModel,   ///< The model returned a non-finite F(x,t) or B(x,t).
  NonFiniteResult,  ///< The series or the control came out non-finite (overflow).
  RiccatiFailed,    ///< SDRE only: the online CARE solve failed (see its diagnostics).
};

/// Name of a status ("Ok", "NonFiniteInput", ...).
[[nodiscard]] const char* to_string(ControlStatus status) noexcept;

/// Design of a theta-D controller for a model with N states and M inputs.
template <int N, int M>
struct ThetaDDesign {
  using StateMatrix = Eigen::Matrix<double, N, N>;
  using InputMatrix = Eigen::Matrix<double, N, M>;
  using InputWeight = Eigen::Matrix<double, M, M>;

  StateMatrix Q;                          ///< state weight (Eq. 2), symmetric >= 0
  InputWeight R;                          ///< input weight (Eq. 2), symmetric > 0 (ConstantR)
  StateMatrix A0;                         ///< constant part of F (Eq. 7); paper: F(x0) (Eq. 31)
  InputMatrix g0;                         ///< constant part of B (Eq. 7) (ConstantR only)
  InputForm input_form = InputForm::ConstantR;
  int terms = 2;                          ///< K, number of correction terms T1..TK (>= 0)
  std::vector<double> k;                  ///< k_i, i = 1..K (Eq. 20), finite
  std::vector<double> a;                  ///< a_i, i = 1..K (Eq. 20), finite, >= 0
  CareOptions care{};                     ///< options of the offline CARE for T0
  /// Newton-Kleinman refinement steps of T0 after the Schur solve (Kleinman 1968: solve
  /// X+ Acl + Acl^T X+ = -(Q + X G0 X), Acl = A0 - G0 X); a step is kept only if it lowers
  /// the CARE residual. The Schur solution of a badly scaled problem (the RLV's Q spans
  /// 7 orders of magnitude) carries ~1e-8 relative error; one step brings it to ~1e-15.
  int t0_refinement_steps = 2;
  LyapunovOperatorOptions lyapunov{};     ///< options of the Lyapunov operator
  /// Use the structured online path (file comment: declared F block, G0 support, costate
  /// rows). false = the general dense recursion (same result to rounding; for comparison).
  bool exploit_structure = true;

  /// Checks internal consistency. @throws std::invalid_argument naming the field and the
  /// violated condition: Q/A0 not square or of different sizes or empty; non-finite
  /// entries; Q not symmetric or not PSD; terms < 0; k/a sizes != terms; a_i < 0 or
  /// non-finite k_i/a_i; and for ConstantR: g0 rows != n, R not m x m (m = g0 cols),
  /// R not symmetric or not positive definite. Invalid care/lyapunov options.
  void validate() const;
};

namespace detail {
[[noreturn]] void throw_invalid(const std::string& what);

/// ||A^T X + X A - X G X + Q||_F / (2 ||X A||_F + ||X G X||_F + ||Q||_F) (as CareResult).
template <int N>
double care_residual(const Eigen::Matrix<double, N, N>& A, const Eigen::Matrix<double, N, N>& G,
                     const Eigen::Matrix<double, N, N>& Q, const Eigen::Matrix<double, N, N>& X) {
  const Eigen::Matrix<double, N, N> XA = X * A;
  const Eigen::Matrix<double, N, N> XGX = X * G * X;
  const double den = 2.0 * XA.norm() + XGX.norm() + Q.norm();
  return den > 0.0 ? (XA + XA.transpose() - XGX + Q).norm() / den : 0.0;
}

/// Newton-Kleinman refinement of a stabilizing CARE solution in place (offline; allocates).
/// Each step solves X+ Acl + Acl^T X+ = -(Q + X G X), Acl = A - G X (Bartels-Stewart), and
/// is kept only if the residual decreases and A - G X+ stays Hurwitz.
template <int N>
void refine_care(const Eigen::Matrix<double, N, N>& A, const Eigen::Matrix<double, N, N>& G,
                 const Eigen::Matrix<double, N, N>& Q, int steps, CareResult<N>& r) {
  using Mat = Eigen::Matrix<double, N, N>;
  double res = care_residual<N>(A, G, Q, r.X);
  for (int it = 0; it < steps; ++it) {
    const Mat acl = A - G * r.X;
    Mat W = -(Q + r.X * G * r.X);
    W = (0.5 * (W + W.transpose())).eval();
    Mat Xn = solve_lyapunov(acl, W);
    Xn = (0.5 * (Xn + Xn.transpose())).eval();
    const double res_n = care_residual<N>(A, G, Q, Xn);
    if (!(res_n < res)) break;
    const Mat acl_n = A - G * Xn;
    Eigen::EigenSolver<Mat> es(acl_n, false);
    if (es.info() != Eigen::Success || !(es.eigenvalues().real().maxCoeff() < 0.0)) break;
    r.X = Xn;
    r.relative_residual = res_n;
    r.closed_loop_eigenvalues = es.eigenvalues();
    res = res_n;
  }
}
double symmetry_tolerance(double norm) noexcept;

/// True iff every entry is finite: x * 0 is +-0 for finite x and NaN for inf or NaN, so
/// the sum is finite exactly when all entries are. Branch-free and vectorized (the
/// online law checks its inputs, F and every T_i each cycle); no allocation.
template <class Derived>
[[nodiscard]] bool all_finite(const Eigen::DenseBase<Derived>& m) noexcept {
  return std::isfinite((m.derived().array() * 0.0).sum());
}

template <class Mat>
void check_finite(const Mat& m, const char* name) {
  if (!m.allFinite()) throw_invalid(std::string("ThetaDDesign.") + name + " has a non-finite entry");
}
template <class Mat>
void check_symmetric(const Mat& m, const char* name) {
  if (!((m - m.transpose()).cwiseAbs().maxCoeff() <= symmetry_tolerance(m.cwiseAbs().maxCoeff())))
    throw_invalid(std::string("ThetaDDesign.") + name + " must be symmetric");
}
}  // namespace detail

template <int N, int M>
void ThetaDDesign<N, M>::validate() const {
  using detail::throw_invalid;
  const Eigen::Index n = Q.rows();
  if (n < 1 || Q.cols() != n)
    throw_invalid("ThetaDDesign.Q must be square and non-empty, got " + std::to_string(Q.rows()) +
                  "x" + std::to_string(Q.cols()));
  if (A0.rows() != n || A0.cols() != n)
    throw_invalid("ThetaDDesign.A0 must be " + std::to_string(n) + "x" + std::to_string(n) +
                  " (the size of Q), got " + std::to_string(A0.rows()) + "x" +
                  std::to_string(A0.cols()));
  detail::check_finite(Q, "Q");
  detail::check_finite(A0, "A0");
  detail::check_symmetric(Q, "Q");
  {
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(Eigen::MatrixXd(Q), Eigen::EigenvaluesOnly);
    const double tol = 1e3 * std::numeric_limits<double>::epsilon() * std::max(1.0, Q.norm());
    if (!(es.eigenvalues().minCoeff() >= -tol))
      throw_invalid("ThetaDDesign.Q must be positive semidefinite, min eigenvalue " +
                    std::to_string(es.eigenvalues().minCoeff()));
  }
  if (input_form == InputForm::ConstantR) {
    if (g0.rows() != n || g0.cols() < 1)
      throw_invalid("ThetaDDesign.g0 must have " + std::to_string(n) +
                    " rows and >= 1 column, got " + std::to_string(g0.rows()) + "x" +
                    std::to_string(g0.cols()));
    const Eigen::Index m = g0.cols();
    if (R.rows() != m || R.cols() != m)
      throw_invalid("ThetaDDesign.R must be " + std::to_string(m) + "x" + std::to_string(m) +
                    " (columns of g0), got " + std::to_string(R.rows()) + "x" +
                    std::to_string(R.cols()));
    detail::check_finite(g0, "g0");
    detail::check_finite(R, "R");
    detail::check_symmetric(R, "R");
    Eigen::LLT<Eigen::MatrixXd> llt{Eigen::MatrixXd(R)};
    if (llt.info() != Eigen::Success) throw_invalid("ThetaDDesign.R must be positive definite");
  }
  if (terms < 0) throw_invalid("ThetaDDesign.terms must be >= 0, got " + std::to_string(terms));
  if (k.size() != static_cast<std::size_t>(terms))
    throw_invalid("ThetaDDesign.k must have `terms` = " + std::to_string(terms) +
                  " entries, got " + std::to_string(k.size()));
  if (a.size() != static_cast<std::size_t>(terms))
    throw_invalid("ThetaDDesign.a must have `terms` = " + std::to_string(terms) +
                  " entries, got " + std::to_string(a.size()));
  for (int i = 0; i < terms; ++i) {
    if (!std::isfinite(k[static_cast<std::size_t>(i)]))
      throw_invalid("ThetaDDesign.k[" + std::to_string(i) + "] must be finite");
    const double ai = a[static_cast<std::size_t>(i)];
    if (!(std::isfinite(ai) && ai >= 0.0))
      throw_invalid("ThetaDDesign.a[" + std::to_string(i) + "] must be finite and >= 0, got " +
                    std::to_string(ai));
  }
  if (t0_refinement_steps < 0)
    throw_invalid("ThetaDDesign.t0_refinement_steps must be >= 0, got " + std::to_string(t0_refinement_steps));
  care.validate();
  lyapunov.validate();
}

/// What the structured online path exploits, decided at synthesis (see the file comment).
struct ThetaDStructure {
  bool f_block = false;       ///< (a) A~ confined to the model's declared block of F
  int f_rows = 0;             ///< |r|, rows of that block (0 if !f_block)
  int f_cols = 0;             ///< |c|, columns of that block (0 if !f_block)
  bool g_support = false;     ///< (b) G0 has zero rows: |s| < n
  int support = 0;            ///< |s|, rows of G0 with a nonzero entry
  bool costate_rows = false;  ///< (c) control() forms only rows s of the last term
};

/// The theta-D controller for an SDC model (see the file comment for the equations).
///
/// Construction = synthesis (offline): validates the design against the model, solves
/// T0 = CARE(A0, G0, Q) (Eq. 11), checks Acl = A0 - G0 T0 Hurwitz and builds the
/// LyapunovOperator once. Online: control() / gain() run the recursion of Eqs. (12)-(14)
/// with the (18)-(20) damping for the given K, noexcept and without heap allocation.
///
/// The controller holds its own copy of the model; per-cycle model data (the RLV's
/// inertia and sensed attitude) are set through model() before each call.
/// Not thread-safe (internal workspace): one controller per thread.
template <SdcModel Model>
class ThetaDController {
 public:
  static constexpr int N = Model::kStates;
  static constexpr int M = Model::kInputs;
  using Design = ThetaDDesign<N, M>;
  using StateVector = typename Model::StateVector;
  using InputVector = typename Model::InputVector;
  using StateMatrix = typename Model::StateMatrix;
  using InputMatrix = typename Model::InputMatrix;
  using InputWeight = typename Model::InputWeight;

  /// Synthesizes the controller.
  /// @throws std::invalid_argument on a bad design (Design::validate), sizes that do not
  ///   match the model (Q n x n, g0 n x m, R m x m), ScheduledG with a model that is not a
  ///   ScheduledGModel, no stabilizing T0 (CARE status, e.g. (A0, g0) not stabilizable),
  ///   or an Acl that is not Hurwitz / near-singular for the Lyapunov operator.
  ThetaDController(const Model& model, const Design& design);

  /// u = -R^-1 B(x,t)^T P(x,t) x (Eqs. 15, 33). noexcept, no heap allocation.
  /// On a status other than Ok, u is set to zero (no actuation) and the stored terms
  /// T(i), i >= 1, are not meaningful.
  [[nodiscard]] ControlStatus control(const StateVector& x, double t, InputVector& u) noexcept;

  /// P(x,t) = T0 + ... + TK (Eq. 34). noexcept, no heap allocation.
  /// On a status other than Ok, P is set to T0 (the fixed-gain LQR value).
  [[nodiscard]] ControlStatus gain(const StateVector& x, double t, StateMatrix& P) noexcept;

  /// T0 of Eq. (11) (constant).
  [[nodiscard]] const StateMatrix& T0() const noexcept { return T_[0]; }
  /// T_i of the last successful control()/gain() call, 0 <= i <= terms()
  /// (T(0) = T0). Exception: when structure().costate_rows, control() forms only rows of
  /// T_K, so T(terms()) is that of the last gain() call. @throws std::out_of_range for i
  /// outside [0, terms()].
  [[nodiscard]] const StateMatrix& T(int i) const;
  /// eps_i(t) = 1 - k_i exp(-a_i t), i = 1..terms() (Eq. 20); unchecked index.
  [[nodiscard]] double epsilon(int i, double t) const noexcept {
    const auto j = static_cast<std::size_t>(i - 1);
    return 1.0 - design_.k[j] * std::exp(-design_.a[j] * t);
  }
  [[nodiscard]] int terms() const noexcept { return design_.terms; }
  /// Acl = A0 - G0 T0.
  [[nodiscard]] const StateMatrix& closed_loop_matrix() const noexcept { return lyap_.closed_loop_matrix(); }
  /// G0 = g0 R^-1 g0^T (ConstantR) or model.G() (ScheduledG).
  [[nodiscard]] const StateMatrix& G0() const noexcept { return G0_; }
  [[nodiscard]] const LyapunovOperator<N>& lyapunov_operator() const noexcept { return lyap_; }
  /// Diagnostics of the offline CARE solve for T0 (residual, rcond, closed-loop eigenvalues).
  [[nodiscard]] const CareResult<N>& synthesis() const noexcept { return t0_result_; }
  [[nodiscard]] const Design& design() const noexcept { return design_; }
  /// What the online law exploits (all false with design.exploit_structure = false).
  [[nodiscard]] const ThetaDStructure& structure() const noexcept { return structure_; }
  [[nodiscard]] Model& model() noexcept { return model_; }
  [[nodiscard]] const Model& model() const noexcept { return model_; }

 private:
  static CareResult<N> synthesize_t0(const Model& model, const Design& design, StateMatrix& G0,
                                     InputWeight& Rinv);
  static StateMatrix closed_loop(const Design& design, const StateMatrix& G0, const CareResult<N>& r);
  void setup_structure();
  ControlStatus series(const StateVector& x, double t, bool rows_only_last) noexcept;

  static constexpr int kVech = detail::vech_size(N);
  using VechVector = Eigen::Matrix<double, kVech, 1>;
  using IndexList = Eigen::Matrix<int, Eigen::Dynamic, 1, 0, N, 1>;
  using VechIndexList = Eigen::Matrix<int, Eigen::Dynamic, 1, 0, kVech, 1>;
  using Block = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, N, N>;
  using IndexBlock = Eigen::Matrix<int, Eigen::Dynamic, Eigen::Dynamic, 0, N, N>;
  using VechBlock = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kVech, kVech>;
  using VechSub = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kVech, 1>;
  using ConstVecMap = Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, 1>>;

  Model model_;
  Design design_;
  InputWeight Rinv_;
  StateMatrix G0_;
  CareResult<N> t0_result_;
  LyapunovOperator<N> lyap_;
  InputMatrix g0Rinv_;      // g0 R^-1 (ConstantR)
  // workspace
  StateMatrix F_, At_, W_, tmp_, M1_, M2_;
  InputMatrix B_, gt_, gtRinv_;
  StateVector lambda_;
  InputVector v_;
  std::vector<StateMatrix> T_;  // T_0..T_K
  // structured path (setup_structure)
  ThetaDStructure structure_;
  bool structured_ = false;     // any of (a)-(c)
  IndexList f_rows_, f_cols_;   // r, c
  IndexList s_;                 // s
  Block Arc_, Gs_;              // A~(r, c), G0(s, s)
  StateMatrix Yc_, ZG_;         // Y = T_{i-1} A~ (zero outside columns c); first |s| columns: Z_j G0(s, s)
  VechIndexList jc_i_, jc_j_;   // (row, col) of the vech entries touching c, in vech order
  IndexBlock pos_s_;            // pos_s_(k, b): position in J_s of the entry (s_k, b)
  VechBlock Lc_, Ls_, Lsc_;     // L_h^-1(:, J_c), L_h^-1(J_s, :), L_h^-1(J_s, J_c)
  VechBlock C1_, C1s_;          // first term precomposed: L_h^-1(:, J_c) M, L_h^-1(J_s, J_c) M
  bool c1_ = false;             // C1_ (and C1s_ with costate_rows) in use
  VechVector w_, t_;            // vech(W), vech(T)
  VechSub wc_, ts_;             // w(J_c), t(J_s)
};

// ---------------------------------------------------------------------------------
// Implementation.

template <SdcModel Model>
auto ThetaDController<Model>::synthesize_t0(const Model& model,
                                                                  const Design& design,
                                                                  StateMatrix& G0,
                                                                  InputWeight& Rinv) -> CareResult<N> {
  design.validate();
  const Eigen::Index n = model.states();
  const Eigen::Index m = model.inputs();
  if (design.Q.rows() != n)
    detail::throw_invalid("ThetaDDesign.Q must be " + std::to_string(n) + "x" + std::to_string(n) +
                          " (the model's states()), got " + std::to_string(design.Q.rows()));
  if (design.input_form == InputForm::ConstantR) {
    if (design.g0.cols() != m)
      detail::throw_invalid("ThetaDDesign.g0 must have " + std::to_string(m) +
                            " columns (the model's inputs()), got " + std::to_string(design.g0.cols()));
    Rinv = design.R.inverse();
    Rinv = (0.5 * (Rinv + Rinv.transpose())).eval();
    G0 = design.g0 * Rinv * design.g0.transpose();
    G0 = (0.5 * (G0 + G0.transpose())).eval();
  } else {
    if constexpr (ScheduledGModel<Model>) {
      G0.setZero(n, n);
      model.G(G0);
      Rinv.setZero(m, m);
    } else {
      detail::throw_invalid(
          "ThetaDDesign.input_form = ScheduledG needs a model with G() and input_from_costate()");
    }
  }
  CareResult<N> r = solve_care_g(design.A0, G0, design.Q, design.care);
  if (!r.ok())
    detail::throw_invalid(std::string("ThetaDDesign: CARE(A0, G0, Q) of Eq. (11) has no stabilizing "
                                      "solution (is (A0, g0) stabilizable?): status ") +
                          to_string(r.status));
  detail::refine_care<N>(design.A0, G0, design.Q, design.t0_refinement_steps, r);
  return r;
}

template <SdcModel Model>
typename ThetaDController<Model>::StateMatrix ThetaDController<Model>::closed_loop(
    const Design& design, const StateMatrix& G0, const CareResult<N>& r) {
  StateMatrix acl = design.A0 - G0 * r.X;
  return acl;
}

template <SdcModel Model>
ThetaDController<Model>::ThetaDController(const Model& model, const Design& design)
    : model_(model),
      design_(design),
      t0_result_(synthesize_t0(model, design, G0_, Rinv_)),
      lyap_(closed_loop(design, G0_, t0_result_), design.lyapunov) {
  const Eigen::Index n = model_.states();
  const Eigen::Index m = model_.inputs();
  if (design_.input_form == InputForm::ConstantR) {
    g0Rinv_ = design_.g0 * Rinv_;
  } else {
    g0Rinv_.setZero(n, m);
  }
  F_.setZero(n, n);
  At_.setZero(n, n);
  W_.setZero(n, n);
  tmp_.setZero(n, n);
  M1_.setZero(n, n);
  M2_.setZero(n, n);
  B_.setZero(n, m);
  gt_.setZero(n, m);
  gtRinv_.setZero(n, m);
  lambda_.setZero(n);
  v_.setZero(m);
  T_.assign(static_cast<std::size_t>(design_.terms) + 1, StateMatrix::Zero(n, n));
  T_[0] = t0_result_.X;
  setup_structure();
}

template <SdcModel Model>
void ThetaDController<Model>::setup_structure() {
  using Index = Eigen::Index;
  const Index n = model_.states();
  const int K = design_.terms;
  structure_ = ThetaDStructure{};
  structure_.support = static_cast<int>(n);
  if (!design_.exploit_structure || K == 0) return;
  std::vector<char> in_c(static_cast<std::size_t>(n), 0), in_s(static_cast<std::size_t>(n), 0);

  // (a) the declared block of F; A0 must agree with F outside it.
  if constexpr (DeclaresFVariation<Model>) {
    const SdcVariation v = model_.f_variation();
    auto check = [n](const std::vector<int>& idx, const char* what) {
      for (std::size_t q = 0; q < idx.size(); ++q)
        if (idx[q] < 0 || idx[q] >= n || (q > 0 && idx[q] <= idx[q - 1]))
          detail::throw_invalid(std::string("model.f_variation().") + what +
                                " must be strictly increasing indices in [0, states())");
    };
    check(v.rows, "rows");
    check(v.cols, "cols");
    std::vector<char> in_r(static_cast<std::size_t>(n), 0);
    for (int i : v.rows) in_r[static_cast<std::size_t>(i)] = 1;
    for (int j : v.cols) in_c[static_cast<std::size_t>(j)] = 1;
    StateMatrix F0 = StateMatrix::Zero(n, n);
    model_.F(StateVector::Zero(n), 0.0, F0);
    bool agree = F0.allFinite();
    for (Index j = 0; j < n && agree; ++j)
      for (Index i = 0; i < n; ++i)
        if (!(in_r[static_cast<std::size_t>(i)] && in_c[static_cast<std::size_t>(j)]) &&
            F0(i, j) != design_.A0(i, j)) {
          agree = false;
          break;
        }
    if (agree) {
      structure_.f_block = true;
      structure_.f_rows = static_cast<int>(v.rows.size());
      structure_.f_cols = static_cast<int>(v.cols.size());
      f_rows_.resize(structure_.f_rows);
      f_cols_.resize(structure_.f_cols);
      for (int a = 0; a < structure_.f_rows; ++a) f_rows_(a) = v.rows[static_cast<std::size_t>(a)];
      for (int b = 0; b < structure_.f_cols; ++b) f_cols_(b) = v.cols[static_cast<std::size_t>(b)];
      Arc_.setZero(structure_.f_rows, structure_.f_cols);
      Yc_.setZero(n, n);  // Y = T_{i-1} A~: only the columns c are ever written
    } else {
      std::fill(in_c.begin(), in_c.end(), 0);
    }
  }

  // (b) the support of G0 (exact zeros).
  int ns = 0;
  for (Index i = 0; i < n; ++i)
    if (!(G0_.row(i).isZero(0.0) && G0_.col(i).isZero(0.0))) {
      in_s[static_cast<std::size_t>(i)] = 1;
      ++ns;
    }
  structure_.support = ns;
  if (ns < n) {
    structure_.g_support = true;
    s_.resize(ns);
    for (Index i = 0, k = 0; i < n; ++i)
      if (in_s[static_cast<std::size_t>(i)]) s_(k++) = static_cast<int>(i);
    Gs_.resize(ns, ns);
    for (int b = 0; b < ns; ++b)
      for (int a = 0; a < ns; ++a) Gs_(a, b) = G0_(s_(a), s_(b));
    ZG_.setZero(n, n);  // first ns columns used
  }

  // (c) vech sub-blocks of L_h^-1 (dense-inverse operator only; with the Schur method
  // only (b) applies and every term is a full solve()).
  const Index nv = n * (n + 1) / 2;
  if (lyap_.method() != LyapunovMethod::DenseInverse) {
    structure_.f_block = false;
    structured_ = structure_.g_support;
    return;
  }
  const auto& Linv = lyap_.inverse_matrix();
  using L = LyapunovOperator<N>;
  std::vector<Index> jc, js;
  std::vector<Index> js_pos(static_cast<std::size_t>(nv), -1);
  for (Index j = 0; j < n; ++j)
    for (Index i = 0; i <= j; ++i) {
      const auto ui = static_cast<std::size_t>(i), uj = static_cast<std::size_t>(j);
      if (in_c[ui] || in_c[uj]) jc.push_back(L::index(i, j));
      if (in_s[ui] || in_s[uj]) {
        js_pos[static_cast<std::size_t>(L::index(i, j))] = static_cast<Index>(js.size());
        js.push_back(L::index(i, j));
      }
    }
  const auto njc = static_cast<Index>(jc.size()), njs = static_cast<Index>(js.size());
  if (structure_.f_block) {
    jc_i_.resize(njc);
    jc_j_.resize(njc);
    Lc_.resize(nv, njc);
    for (Index q = 0; q < njc; ++q) {
      Lc_.col(q) = Linv.col(jc[static_cast<std::size_t>(q)]);
    }
    for (Index j = 0, q = 0; j < n; ++j)
      for (Index i = 0; i <= j; ++i)
        if (in_c[static_cast<std::size_t>(i)] || in_c[static_cast<std::size_t>(j)]) {
          jc_i_(q) = static_cast<int>(i);
          jc_j_(q) = static_cast<int>(j);
          ++q;
        }
    wc_.setZero(njc);
    // The first term with g~ = 0: w(J_c) of W_1 = -(Y + Y^T), Y = T0 A~, is linear in the
    // nr x nc entries of A~(r, c), w(J_c) = M vec(A~(r, c)), so
    // vech(T_1) = eps_1 (L_h^-1(:, J_c) M) vec(A~(r, c)): one nv x (nr nc) product instead
    // of forming Y and an nv x |J_c| product. Used when nr nc < |J_c| (RLV: 18 < 24).
    const Index nr = f_rows_.size(), nc = f_cols_.size();
    if (nr * nc < njc) {
      VechBlock M = VechBlock::Zero(njc, nr * nc);
      const StateMatrix& T0 = T_[0];
      for (Index q = 0; q < njc; ++q) {
        const Index r = jc_i_(q), j = jc_j_(q);
        for (Index b = 0; b < nc; ++b)
          for (Index a = 0; a < nr; ++a) {
            double d = 0.0;  // d w_q / d A~(r_a, c_b), w_q = -(Y(r, j) + Y(j, r))
            if (j == f_cols_(b)) d -= T0(r, f_rows_(a));
            if (r == f_cols_(b)) d -= T0(j, f_rows_(a));
            M(q, a + b * nr) = d;
          }
      }
      C1_.noalias() = Lc_ * M;
      c1_ = true;
      if (design_.input_form == InputForm::ScheduledG && structure_.g_support) {
        VechBlock Lsc(njs, njc);
        for (Index b = 0; b < njc; ++b)
          for (Index a = 0; a < njs; ++a) Lsc(a, b) = Linv(js[static_cast<std::size_t>(a)], jc[static_cast<std::size_t>(b)]);
        C1s_.noalias() = Lsc * M;
      }
    }
  }
  if (design_.input_form == InputForm::ScheduledG && structure_.g_support) {
    structure_.costate_rows = true;
    Ls_.resize(njs, nv);
    for (Index q = 0; q < njs; ++q) Ls_.row(q) = Linv.row(js[static_cast<std::size_t>(q)]);
    if (structure_.f_block) {
      Lsc_.resize(njs, njc);
      for (Index b = 0; b < njc; ++b)
        for (Index a = 0; a < njs; ++a) Lsc_(a, b) = Linv(js[static_cast<std::size_t>(a)], jc[static_cast<std::size_t>(b)]);
    }
    pos_s_.resize(ns, n);
    for (Index k = 0; k < ns; ++k)
      for (Index b = 0; b < n; ++b) {
        const Index a = s_(k);
        pos_s_(k, b) = static_cast<int>(js_pos[static_cast<std::size_t>(L::index(std::min(a, b), std::max(a, b)))]);
      }
    ts_.setZero(njs);
  }
  w_.setZero(nv);
  t_.setZero(nv);
  structured_ = structure_.f_block || structure_.g_support || structure_.costate_rows;
}

template <SdcModel Model>
const typename ThetaDController<Model>::StateMatrix& ThetaDController<Model>::T(int i) const {
  if (i < 0 || i > design_.terms)
    throw std::out_of_range("ThetaDController::T: index " + std::to_string(i) + " outside [0, " +
                            std::to_string(design_.terms) + "]");
  return T_[static_cast<std::size_t>(i)];
}

// The recursion of Eqs. (12)-(14) with the eps_i damping of Eqs. (18)-(20); fills T_[1..K]
// (with rows_only_last: T_[1..K-1] and the rows J_s of vech(T_K) in ts_).
template <SdcModel Model>
ControlStatus ThetaDController<Model>::series(const StateVector& x, double t, bool rows_only_last) noexcept {
  using Index = Eigen::Index;
  if (x.size() != model_.states() || !detail::all_finite(x) || !std::isfinite(t))
    return ControlStatus::NonFiniteInput;
  const int K = design_.terms;
  if (K == 0) return ControlStatus::Ok;
  const Index n = model_.states();

  model_.F(x, t, F_);
  if (!detail::all_finite(F_)) return ControlStatus::NonFiniteModel;
  if (structure_.f_block) {  // only the block A~(r, c) is nonzero (structure (a))
    for (Index b = 0; b < f_cols_.size(); ++b)
      for (Index a = 0; a < f_rows_.size(); ++a)
        Arc_(a, b) = F_(f_rows_(a), f_cols_(b)) - design_.A0(f_rows_(a), f_cols_(b));
  } else {
    At_ = F_ - design_.A0;  // A~ = F(x,t) - A0
  }

  bool has_gt = false;  // g~ = B(x,t) - g0 (ConstantR only; it vanishes in the ScheduledG form)
  if (design_.input_form == InputForm::ConstantR) {
    model_.B(x, t, B_);
    if (!B_.allFinite()) return ControlStatus::NonFiniteModel;
    gt_ = B_ - design_.g0;
    has_gt = !gt_.isZero(0.0);
    if (has_gt) {
      // M1 = g0 R^-1 g~^T + g~ R^-1 g0^T,  M2 = g~ R^-1 g~^T
      M1_.noalias() = g0Rinv_ * gt_.transpose();
      tmp_ = M1_.transpose();
      M1_ += tmp_;
      gtRinv_.noalias() = gt_ * Rinv_;
      M2_.noalias() = gtRinv_ * gt_.transpose();
    }
  }

  const auto& Linv = lyap_.inverse_matrix();
  // Structure (a) with g~ = 0: vech(W_i) is formed straight from Y(:, c) (plus the G0 sum,
  // held in W_), without assembling the zero part of -(Y + Y^T).
  const bool direct = structure_.f_block && !has_gt;
  // (-(Y + Y^T))(r, j), Y = T_{i-1} A~ (Yc_ holds Y: its columns outside c stay zero)
  auto y_part = [this](Index r, Index j) { return -(Yc_(r, j) + Yc_(j, r)); };
  for (int i = 1; i <= K; ++i) {
    const auto ui = static_cast<std::size_t>(i);
    const StateMatrix& Tp = T_[ui - 1];
    bool w_set = false;  // W_ holds a part of W_i
    // The first term from the precomposed C1 (setup_structure): no Y, no W_1.
    const bool precomposed = c1_ && direct && i == 1;
    // -(T_{i-1} A~ + A~^T T_{i-1}) = -(Y + Y^T), Y = T_{i-1} A~ (T_{i-1} symmetric)
    if (structure_.f_block) {
      // Y(:, c_b) = sum_a T_{i-1}(:, r_a) A~(r_a, c_b); the other columns of Y are zero.
      // (Column axpys on full-length columns: fixed-size, vectorized for fixed N.)
      for (Index b = 0; b < f_cols_.size() && !precomposed; ++b) {
        auto y = Yc_.col(f_cols_(b));
        y.setZero();
        for (Index a = 0; a < f_rows_.size(); ++a) y.noalias() += Arc_(a, b) * Tp.col(f_rows_(a));
      }
      if (!direct) {
        W_.setZero();
        for (Index b = 0; b < f_cols_.size(); ++b) {
          W_.col(f_cols_(b)) -= Yc_.col(f_cols_(b));
          W_.row(f_cols_(b)) -= Yc_.col(f_cols_(b)).transpose();
        }
        w_set = true;
      }
    } else {
      tmp_.noalias() = Tp * At_;
      W_ = -tmp_;
      W_ -= tmp_.transpose();
      w_set = true;
    }
    if (has_gt) {
      for (int j = 0; j <= i - 1; ++j) {  // sum_{j=0}^{i-1} T_j M1 T_{i-1-j}
        tmp_.noalias() = T_[static_cast<std::size_t>(j)] * M1_;
        W_.noalias() += tmp_ * T_[static_cast<std::size_t>(i - 1 - j)];
      }
      for (int j = 0; j <= i - 2; ++j) {  // sum_{j=0}^{i-2} T_j M2 T_{i-2-j}
        tmp_.noalias() = T_[static_cast<std::size_t>(j)] * M2_;
        W_.noalias() += tmp_ * T_[static_cast<std::size_t>(i - 2 - j)];
      }
    }
    for (int j = 1; j <= i - 1; ++j) {  // sum_{j=1}^{i-1} T_j G0 T_{i-j}
      if (structure_.g_support) {       // = Z_j G0(s, s) Z_{i-j}^T, Z = T(:, s) (structure (b))
        const StateMatrix& Tj = T_[static_cast<std::size_t>(j)];
        const StateMatrix& Tk = T_[static_cast<std::size_t>(i - j)];
        const Index ns = s_.size();
        for (Index b = 0; b < ns; ++b) {  // ZG(:, b) = sum_k T_j(:, s_k) G0(s_k, s_b)
          auto z = ZG_.col(b);
          z.setZero();
          for (Index k = 0; k < ns; ++k) z.noalias() += Gs_(k, b) * Tj.col(s_(k));
        }
        for (Index k = 0; k < ns; ++k) {
          if (!w_set && k == 0) W_.noalias() = ZG_.col(0) * Tk.col(s_(0)).transpose();
          else W_.noalias() += ZG_.col(k) * Tk.col(s_(k)).transpose();
        }
        if (!w_set && ns == 0) W_.setZero();
      } else {
        tmp_.noalias() = T_[static_cast<std::size_t>(j)] * G0_;
        if (w_set) W_.noalias() += tmp_ * T_[static_cast<std::size_t>(i - j)];
        else W_.noalias() = tmp_ * T_[static_cast<std::size_t>(i - j)];
      }
      w_set = true;
    }
    // Eq. (19): right-hand side minus D_i = eps_i(t) x right-hand side
    const double eps = epsilon(i, t);
    if (!structured_ || lyap_.method() != LyapunovMethod::DenseInverse) {
      W_ *= eps;
      lyap_.solve(W_, T_[ui]);
      continue;
    }
    // W_1 lives on the vech entries J_c when A~ has the F block and g~ = 0 (structure (a))
    const bool sparse_w = direct && i == 1;
    const ConstVecMap arc(Arc_.data(), Arc_.size());  // vec(A~(r, c)), column-major
    if (precomposed) {
      // vech(T_1) straight from vec(A~(r, c)) below
    } else if (sparse_w) {
      for (Index q = 0; q < jc_i_.size(); ++q) wc_(q) = y_part(jc_i_(q), jc_j_(q));
    } else {
      if (direct) {  // W_ holds the G0 sum (if any); add -(Y + Y^T), nonzero on rows/cols c
        if (!w_set) W_.setZero();
        for (Index b = 0; b < f_cols_.size(); ++b) {
          const Index cb = f_cols_(b);
          W_.col(cb) -= Yc_.col(cb);
          W_.row(cb) -= Yc_.col(cb).transpose();
        }
      }
      // vech(W): the upper triangle column by column, one contiguous segment per column
      for (Index j = 0, q = 0; j < n; q += j + 1, ++j) w_.segment(q, j + 1) = W_.col(j).head(j + 1);
    }
    if (rows_only_last && i == K) {  // only the rows J_s of vech(T_K) (structure (c))
      if (precomposed) ts_.noalias() = eps * (C1s_ * arc);
      else if (sparse_w) ts_.noalias() = eps * (Lsc_ * wc_);
      else ts_.noalias() = eps * (Ls_ * w_);
      if (!detail::all_finite(ts_)) return ControlStatus::NonFiniteResult;
      break;
    }
    if (precomposed) t_.noalias() = eps * (C1_ * arc);
    else if (sparse_w) t_.noalias() = eps * (Lc_ * wc_);
    else t_.noalias() = eps * (Linv * w_);
    StateMatrix& Ti = T_[ui];  // unvech: the upper triangle by columns, then mirrored
    for (Index j = 0, q = 0; j < n; q += j + 1, ++j) Ti.col(j).head(j + 1) = t_.segment(q, j + 1);
    Ti.template triangularView<Eigen::StrictlyLower>() = Ti.transpose();
  }
  const int full_terms = rows_only_last ? K - 1 : K;
  for (int i = 1; i <= full_terms; ++i)
    if (!detail::all_finite(T_[static_cast<std::size_t>(i)])) return ControlStatus::NonFiniteResult;
  return ControlStatus::Ok;
}

template <SdcModel Model>
ControlStatus ThetaDController<Model>::gain(const StateVector& x, double t, StateMatrix& P) noexcept {
  const ControlStatus s = series(x, t, false);
  P = T_[0];
  if (s != ControlStatus::Ok) return s;
  for (int i = 1; i <= design_.terms; ++i) P += T_[static_cast<std::size_t>(i)];
  return ControlStatus::Ok;
}

template <SdcModel Model>
ControlStatus ThetaDController<Model>::control(const StateVector& x, double t, InputVector& u) noexcept {
  const bool rows = structure_.costate_rows;
  ControlStatus s = series(x, t, rows);
  if (s == ControlStatus::Ok) {
    if (rows) {
      // lambda(s) = sum_{i<K} T_i(s, :) x + T_K(s, :) x, the last from t(J_s) (structure (c));
      // T_i symmetric, so row a is column a. The entries outside s are not read by u.
      const int K = design_.terms;
      lambda_.setZero();
      for (Eigen::Index k = 0; k < s_.size(); ++k) {
        double acc = 0.0;
        for (int i = 0; i < K; ++i) acc += T_[static_cast<std::size_t>(i)].col(s_(k)).dot(x);
        for (Eigen::Index b = 0; b < x.size(); ++b) acc += ts_(pos_s_(k, b)) * x(b);
        lambda_(s_(k)) = acc;
      }
    } else {
      lambda_.noalias() = T_[0] * x;  // lambda = P x = sum_i T_i x
      for (int i = 1; i <= design_.terms; ++i) lambda_.noalias() += T_[static_cast<std::size_t>(i)] * x;
    }
    if (design_.input_form == InputForm::ConstantR) {
      model_.B(x, t, B_);
      if (!B_.allFinite()) {
        s = ControlStatus::NonFiniteModel;
      } else {
        v_.noalias() = B_.transpose() * lambda_;
        u.noalias() = -Rinv_ * v_;  // u = -R^-1 B^T P x
      }
    } else {
      if constexpr (ScheduledGModel<Model>) model_.input_from_costate(x, t, lambda_, u);
    }
    if (s == ControlStatus::Ok && !u.allFinite()) s = ControlStatus::NonFiniteResult;
  }
  if (s != ControlStatus::Ok) u.setZero(model_.inputs());
  return s;
}

}  // namespace thetad
