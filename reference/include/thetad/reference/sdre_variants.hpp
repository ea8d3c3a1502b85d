// thetad/reference/sdre_variants.hpp -- the faster honest SDRE variants of docs/design.md §4, as
// controllers with the interface of SdreController (sdre.hpp).
//
// Equation: as SdreController -- at every call P(x,t) solves
//   Fᵀ P + P F − P G P + Q = 0,  F = F(x,t),  G = B(x,t) R⁻¹ B(x,t)ᵀ (or the model's G),
//   u = −R⁻¹ B(x,t)ᵀ P x        (or model.input_from_costate(x, t, P x, u)),
// but the CARE is solved by a policy `Solver` instead of the Schur method:
//   * SdreSignController          -- matrix sign function with determinant scaling
//                                    (care_sign.hpp);
//   * SdreNewtonKleinmanController -- Newton–Kleinman warm-started from the previous
//                                    cycle's P, Schur fallback (newton_kleinman.hpp).
// A Solver provides `using Options`, `using Result`, a constructor from Options, and
// `const Result& solve_g(A, G, Q) noexcept` with Result::ok() and Result::X.
//
// Safe values on failure (same contract as SdreController):
//   * NonFiniteInput / NonFiniteModel: u = 0, P = last good P (zero before the first).
//   * RiccatiFailed: the last good P is held and applied to the current x; before any
//     success P = 0, u = 0.
// Cost: one CARE solve by the policy per call (see the solver headers). noexcept, no heap
// allocation for fixed sizes.
#pragma once

#include <Eigen/Core>

#include <cmath>
#include <stdexcept>
#include <string>

#include "thetad/reference/care_sign.hpp"
#include "thetad/reference/newton_kleinman.hpp"
#include "thetad/sdc_model.hpp"
#include "thetad/theta_d.hpp"

namespace thetad::reference {

/// Online SDRE controller whose CARE is solved by `Solver` (see the file comment).
/// Not thread-safe (internal workspace): one controller per thread.
template <SdcModel Model, class Solver>
class SdreVariantController {
 public:
  static constexpr int N = Model::kStates;
  static constexpr int M = Model::kInputs;
  static_assert(N > 0 && M > 0, "SDRE variants need compile-time sizes");
  using Design = ThetaDDesign<N, M>;
  using StateVector = typename Model::StateVector;
  using InputVector = typename Model::InputVector;
  using StateMatrix = typename Model::StateMatrix;
  using InputMatrix = typename Model::InputMatrix;
  using InputWeight = typename Model::InputWeight;
  using SolverOptions = typename Solver::Options;

  /// Uses the design's Q, R (ConstantR) or the model's G (ScheduledG); A0, g0, K, k, a
  /// are ignored.
  /// @throws std::invalid_argument if design.validate() or options.validate() fails, Q is
  ///   not n x n, R not m x m (ConstantR), or ScheduledG is requested for a model without G().
  SdreVariantController(const Model& model, const Design& design, const SolverOptions& options = {})
      : model_(model), design_(design), solver_(options) {
    design_.validate();
    if (design_.Q.rows() != N)
      throw std::invalid_argument("SdreVariantController: ThetaDDesign.Q must be " + std::to_string(N) +
                                  "x" + std::to_string(N) + " (the model's states())");
    if (design_.input_form == InputForm::ConstantR) {
      if (design_.R.rows() != M)
        throw std::invalid_argument("SdreVariantController: ThetaDDesign.R must be " + std::to_string(M) +
                                    "x" + std::to_string(M) + " (the model's inputs())");
      Rinv_ = design_.R.inverse();
      Rinv_ = (0.5 * (Rinv_ + Rinv_.transpose())).eval();
    } else {
      if constexpr (ScheduledGModel<Model>) {
        model_.G(G_);
      } else {
        throw std::invalid_argument(
            "SdreVariantController: ThetaDDesign.input_form = ScheduledG needs a model with G() "
            "and input_from_costate()");
      }
      Rinv_.setZero();
    }
  }

  /// u = −R⁻¹ B(x,t)ᵀ P(x,t) x. noexcept; no heap allocation. Safe values: file comment.
  [[nodiscard]] ControlStatus control(const StateVector& x, double t, InputVector& u) noexcept {
    ControlStatus s = solve(x, t);
    if (s == ControlStatus::NonFiniteInput || s == ControlStatus::NonFiniteModel) {
      u.setZero();
      return s;
    }
    lambda_.noalias() = P_ * x;
    if (design_.input_form == InputForm::ConstantR) {
      v_.noalias() = B_.transpose() * lambda_;
      u.noalias() = -Rinv_ * v_;
    } else {
      if constexpr (ScheduledGModel<Model>) model_.input_from_costate(x, t, lambda_, u);
    }
    if (!u.allFinite()) {
      u.setZero();
      if (s == ControlStatus::Ok) s = ControlStatus::NonFiniteResult;
    }
    return s;
  }

  /// P(x,t). noexcept. Safe values: file comment.
  [[nodiscard]] ControlStatus gain(const StateVector& x, double t, StateMatrix& P) noexcept {
    const ControlStatus s = solve(x, t);
    P = P_;
    return s;
  }

  /// The CARE solver (diagnostics of the last solve; Newton–Kleinman's fallback counters).
  [[nodiscard]] const Solver& solver() const noexcept { return solver_; }
  [[nodiscard]] Solver& solver() noexcept { return solver_; }
  [[nodiscard]] bool holding_last_gain() const noexcept { return holding_; }
  [[nodiscard]] const Design& design() const noexcept { return design_; }
  [[nodiscard]] Model& model() noexcept { return model_; }
  [[nodiscard]] const Model& model() const noexcept { return model_; }

 private:
  ControlStatus solve(const StateVector& x, double t) noexcept {
    holding_ = false;
    if (!x.allFinite() || !std::isfinite(t)) return ControlStatus::NonFiniteInput;
    model_.F(x, t, F_);
    if (design_.input_form == InputForm::ConstantR) {
      model_.B(x, t, B_);
      if (!F_.allFinite() || !B_.allFinite()) return ControlStatus::NonFiniteModel;
      BRinv_.noalias() = B_ * Rinv_;
      G_.noalias() = BRinv_ * B_.transpose();
    } else if (!F_.allFinite()) {
      return ControlStatus::NonFiniteModel;
    }
    const auto& r = solver_.solve_g(F_, G_, design_.Q);
    if (!r.ok()) {
      holding_ = true;
      return ControlStatus::RiccatiFailed;
    }
    P_ = r.X;
    return ControlStatus::Ok;
  }

  Model model_;
  Design design_;
  Solver solver_;
  InputWeight Rinv_ = InputWeight::Zero();
  StateMatrix F_ = StateMatrix::Zero(), G_ = StateMatrix::Zero(), P_ = StateMatrix::Zero();
  InputMatrix B_ = InputMatrix::Zero(), BRinv_ = InputMatrix::Zero();
  StateVector lambda_ = StateVector::Zero();
  InputVector v_ = InputVector::Zero();
  bool holding_ = false;
};

template <SdcModel Model>
using SdreSignController = SdreVariantController<Model, SignCareSolver<Model::kStates>>;

template <SdcModel Model>
using SdreNewtonKleinmanController = SdreVariantController<Model, NewtonKleinmanSolver<Model::kStates>>;

}  // namespace thetad::reference

// The variant controllers for the paper's RLV model: instantiated once, in
// reference/src/sdre_variants.cpp (build time).
#include "thetad/rlv_model.hpp"

namespace thetad::reference {
extern template class SdreVariantController<RlvAttitudeModel, SignCareSolver<9>>;
extern template class SdreVariantController<RlvAttitudeModel, NewtonKleinmanSolver<9>>;
}  // namespace thetad::reference
