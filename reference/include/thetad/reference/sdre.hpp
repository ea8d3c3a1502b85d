// thetad/reference/sdre.hpp -- the online SDRE controller theta-D is checked against.
//
// Equation (docs/design.md §4; paper Appendix, Eq. A1): at every call, for the current (x, t),
//   P_SDRE(x,t) = stabilizing solution of F^T P + P F - P G P + Q = 0,
//   F = F(x,t), G = B(x,t) R^-1 B(x,t)^T   (or the model's constant G, ScheduledG form),
//   u = -R^-1 B(x,t)^T P_SDRE x            (or model.input_from_costate(x, t, P x, u)).
// Algorithm: the Schur-method CARE of thetad/care.hpp (Laub 1979) through a reusable,
// allocation-free CareSolver; no warm start, no caching across calls -- the slow, trusted
// reference. Cost: one ordered real Schur form of the 2n x 2n Hamiltonian per call
// (~25 (2n)^3 flops).
//
// It takes the same ThetaDDesign as the theta-D controller and uses only Q, R (ConstantR)
// or the model's G (ScheduledG), and the CARE options; A0, g0, K, k, a are ignored.
// The per-call solve takes the design's CARE options with refinement_steps = 0
// (online_care_options): balancing alone gives the RLV ascent's SDRE solutions to 4e-15
// relative (worst of 188 ascent samples against a long-double-refined SB02MD solution;
// the unbalanced Schur solve: 2e-8), and the Newton-Kleinman step the public default adds would cost ~15% more
// per cycle -- time the comparison with theta-D must not be charged for accuracy it does
// not need.
//
// Outcomes: control()/gain() return a ControlStatus; care_result() holds the last CARE
// diagnostics (status, relative residual, rcond(U11), closed-loop eigenvalues).
// Safe value on failure (documented, never garbage):
//   * NonFiniteInput / NonFiniteModel: u = 0, P = last good P (zero before the first).
//   * RiccatiFailed (no stabilizing solution / singular U11 at this state): the last
//     successfully computed P is held and applied to the current x, u = -R^-1 B^T P_last x
//     ("hold the last gain"); before any success, P = 0 and u = 0.
#pragma once

#include <Eigen/Core>

#include <cmath>
#include <stdexcept>
#include <string>

#include "thetad/care.hpp"
#include "thetad/sdc_model.hpp"
#include "thetad/theta_d.hpp"

namespace thetad::reference {

/// Online SDRE controller for an SDC model (see the file comment).
/// Not thread-safe (internal workspace): one controller per thread.
template <SdcModel Model>
class SdreController {
 public:
  /// The CARE options of the per-call solve: `design` with no refinement step (file comment).
  [[nodiscard]] static CareOptions online_care_options(CareOptions design) noexcept {
    design.refinement_steps = 0;
    return design;
  }

  static constexpr int N = Model::kStates;
  static constexpr int M = Model::kInputs;
  using Design = ThetaDDesign<N, M>;
  using StateVector = typename Model::StateVector;
  using InputVector = typename Model::InputVector;
  using StateMatrix = typename Model::StateMatrix;
  using InputMatrix = typename Model::InputMatrix;
  using InputWeight = typename Model::InputWeight;

  /// @throws std::invalid_argument if design.validate() fails, Q is not n x n, R is not
  ///   m x m (ConstantR), or ScheduledG is requested for a model without G().
  SdreController(const Model& model, const Design& design)
      : model_(model), design_(design), care_(model.states(), online_care_options(design.care)) {
    design_.validate();
    const Eigen::Index n = model_.states();
    const Eigen::Index m = model_.inputs();
    if (design_.Q.rows() != n)
      throw std::invalid_argument("SdreController: ThetaDDesign.Q must be " + std::to_string(n) + "x" +
                                  std::to_string(n) + " (the model's states())");
    if (design_.input_form == InputForm::ConstantR) {
      if (design_.R.rows() != m)
        throw std::invalid_argument("SdreController: ThetaDDesign.R must be " + std::to_string(m) + "x" +
                                    std::to_string(m) + " (the model's inputs())");
      Rinv_ = design_.R.inverse();
      Rinv_ = (0.5 * (Rinv_ + Rinv_.transpose())).eval();
    } else {
      if constexpr (!ScheduledGModel<Model>)
        throw std::invalid_argument(
            "SdreController: ThetaDDesign.input_form = ScheduledG needs a model with G() and "
            "input_from_costate()");
      Rinv_.setZero(m, m);
    }
    F_.setZero(n, n);
    G_.setZero(n, n);
    P_.setZero(n, n);
    B_.setZero(n, m);
    BRinv_.setZero(n, m);
    lambda_.setZero(n);
    v_.setZero(m);
    if constexpr (ScheduledGModel<Model>)
      if (design_.input_form == InputForm::ScheduledG) model_.G(G_);
  }

  /// u = -R^-1 B^T P_SDRE(x,t) x. noexcept; no heap allocation for fixed sizes.
  /// Safe values on failure: see the file comment.
  [[nodiscard]] ControlStatus control(const StateVector& x, double t, InputVector& u) noexcept {
    ControlStatus s = solve(x, t);
    if (s == ControlStatus::NonFiniteInput || s == ControlStatus::NonFiniteModel) {
      u.setZero(model_.inputs());
      return s;
    }
    // Ok, or RiccatiFailed (P_ holds the last good P, or zero).
    lambda_.noalias() = P_ * x;
    if (design_.input_form == InputForm::ConstantR) {
      v_.noalias() = B_.transpose() * lambda_;
      u.noalias() = -Rinv_ * v_;
    } else {
      if constexpr (ScheduledGModel<Model>) model_.input_from_costate(x, t, lambda_, u);
    }
    if (!u.allFinite()) {
      u.setZero(model_.inputs());
      if (s == ControlStatus::Ok) s = ControlStatus::NonFiniteResult;
    }
    return s;
  }

  /// P_SDRE(x,t). noexcept. Safe values on failure: see the file comment.
  [[nodiscard]] ControlStatus gain(const StateVector& x, double t, StateMatrix& P) noexcept {
    const ControlStatus s = solve(x, t);
    P = P_;
    return s;
  }

  /// Diagnostics of the last CARE solve (valid after a call that reached the solver).
  [[nodiscard]] const CareResult<N>& care_result() const noexcept { return care_.result(); }
  /// True if the last call held the previous gain because the CARE solve failed.
  [[nodiscard]] bool holding_last_gain() const noexcept { return holding_; }
  [[nodiscard]] const Design& design() const noexcept { return design_; }
  [[nodiscard]] Model& model() noexcept { return model_; }
  [[nodiscard]] const Model& model() const noexcept { return model_; }

 private:
  // Forms F, G (and B) at (x, t) and solves the CARE; on success P_ = X.
  ControlStatus solve(const StateVector& x, double t) noexcept {
    holding_ = false;
    if (!x.allFinite() || !std::isfinite(t) || x.size() != model_.states())
      return ControlStatus::NonFiniteInput;
    model_.F(x, t, F_);
    if (design_.input_form == InputForm::ConstantR) {
      model_.B(x, t, B_);
      if (!F_.allFinite() || !B_.allFinite()) return ControlStatus::NonFiniteModel;
      BRinv_.noalias() = B_ * Rinv_;
      G_.noalias() = BRinv_ * B_.transpose();  // G = B R^-1 B^T
    } else if (!F_.allFinite()) {
      return ControlStatus::NonFiniteModel;
    }
    const CareResult<N>& r = care_.solve_g(F_, G_, design_.Q);
    if (!r.ok()) {
      holding_ = true;
      return ControlStatus::RiccatiFailed;
    }
    P_ = r.X;
    return ControlStatus::Ok;
  }

  Model model_;
  Design design_;
  CareSolver<N> care_;
  InputWeight Rinv_;
  StateMatrix F_, G_, P_;
  InputMatrix B_, BRinv_;
  StateVector lambda_;
  InputVector v_;
  bool holding_ = false;
};

}  // namespace thetad::reference

// SDRE for the paper's RLV model: instantiated once, in reference/src/sdre.cpp (build time).
#include "thetad/rlv_model.hpp"

namespace thetad::reference {
extern template class SdreController<RlvAttitudeModel>;
}  // namespace thetad::reference
