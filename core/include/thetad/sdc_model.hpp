// thetad/sdc_model.hpp -- the state-dependent-coefficient (SDC) model concept.
//
// A control-affine system  x' = f(x,t) + B(x,t) u  written in SDC ("linear-like") form
//   x' = F(x,t) x + B(x,t) u                                   (paper Eqs. 1, 7, 27)
// is described to thetad by a *model type* M. Both the theta-D controller (core) and the
// online SDRE reference (reference/) are templates on such a model.
//
// A model type M provides (concept SdcModel):
//   static constexpr int kStates, kInputs;   // compile-time sizes, or Eigen::Dynamic
//   using StateVector, InputVector, StateMatrix, InputMatrix, InputWeight;  // Eigen types
//   int states() const noexcept;  int inputs() const noexcept;   // run-time sizes
//   void F(const StateVector& x, double t, StateMatrix& F) const noexcept;
//   void B(const StateVector& x, double t, InputMatrix& B) const noexcept;
// F and B write into caller-owned storage already sized states() x states() and
// states() x inputs(); they must not allocate (they run on the online control path).
// Deriving from SdcTypes<N, M> supplies the constants and the Eigen aliases.
//
// The *constant-R form* (default): the cost weight R is a constant of the design
// (ThetaDDesign::R), and the controller forms u = -R^-1 B(x,t)^T P x.
//
// The *scheduled-G form* (concept ScheduledGModel, the paper's RLV, Sec. IV): R(t) is
// scheduled with the model's own time-varying data so that G = B(x,t) R(t)^-1 B(x,t)^T
// is a constant matrix. Then B does not depend on x, g~ = B - g0 vanishes identically
// (take g0 = B(t)), T0 is constant, and the model maps the co-state lambda = P x to u:
//   void G(StateMatrix& G) const noexcept;                       // the constant G
//   void input_from_costate(const StateVector& x, double t,
//                           const StateVector& lambda, InputVector& u) const noexcept;
//                                                                 // u = -R(t)^-1 B^T lambda
// In that form ThetaDDesign::R and ::g0 are not used (see theta_d.hpp).
//
// *Optional structure hook* (concept DeclaresFVariation): a model may declare where
// F(x,t) can change,
//   SdcVariation f_variation() const;       // offline only (may allocate)
// meaning: F(x,t)(i,j) is the same for every (x,t) and every value of the model's
// per-cycle data unless i is in .rows AND j is in .cols. The theta-D controller then
// knows that A~ = F(x,t) - A0 vanishes outside that block whenever A0 agrees with F
// there (it checks this once at synthesis) and skips the zero products (theta_d.hpp).
// The declaration is the model's claim; its tests must check it (the RLV's does, at
// random states). A model without the hook gets the dense (general) path.
#pragma once

#include <Eigen/Core>

#include <concepts>
#include <vector>

namespace thetad {

/// Compile-time sizes and Eigen storage types of an SDC model with N states and M inputs
/// (either may be Eigen::Dynamic). Derive a model from it to get the aliases the
/// controllers use.
template <int N, int M>
struct SdcTypes {
  static constexpr int kStates = N;
  static constexpr int kInputs = M;
  using StateVector = Eigen::Matrix<double, N, 1>;
  using InputVector = Eigen::Matrix<double, M, 1>;
  using StateMatrix = Eigen::Matrix<double, N, N>;
  using InputMatrix = Eigen::Matrix<double, N, M>;  ///< B(x,t), n x m
  using InputWeight = Eigen::Matrix<double, M, M>;  ///< R, m x m
};

/// An SDC model (see the file comment). F and B must be noexcept.
template <class Model>
concept SdcModel = requires(const Model& m, const typename Model::StateVector& x, double t,
                            typename Model::StateMatrix& F, typename Model::InputMatrix& B) {
  typename Model::InputVector;
  typename Model::InputWeight;
  { Model::kStates } -> std::convertible_to<int>;
  { Model::kInputs } -> std::convertible_to<int>;
  { m.states() } noexcept -> std::convertible_to<int>;
  { m.inputs() } noexcept -> std::convertible_to<int>;
  { m.F(x, t, F) } noexcept;
  { m.B(x, t, B) } noexcept;
};

/// Where F(x,t) may vary (see the file comment): F(i,j) is constant unless i is in rows and
/// j is in cols. Indices 0-based, each list strictly increasing, within [0, states()).
struct SdcVariation {
  std::vector<int> rows;  ///< rows of F that may vary
  std::vector<int> cols;  ///< columns of F that may vary
};

/// An SDC model that declares the block of F(x,t) that may vary (optional hook).
template <class Model>
concept DeclaresFVariation = SdcModel<Model> && requires(const Model& m) {
  { m.f_variation() } -> std::convertible_to<SdcVariation>;
};

/// An SDC model in the scheduled-G form: G = B R(t)^-1 B^T constant, the model maps the
/// co-state P x to the input (see the file comment).
template <class Model>
concept ScheduledGModel =
    SdcModel<Model> &&
    requires(const Model& m, const typename Model::StateVector& x, double t,
             typename Model::StateMatrix& G, typename Model::InputVector& u) {
      { m.G(G) } noexcept;
      { m.input_from_costate(x, t, x, u) } noexcept;
    };

}  // namespace thetad
