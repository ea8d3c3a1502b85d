// thetad/rlv_model.hpp -- the paper's RLV attitude SDC model (Eqs. 21-31) and its design.
//
// State (Eqs. 25-26), n = 9, m = 3:
//   x = [ int e_phi, int e_theta, int e_psi,  omega_x, omega_y, omega_z,  e_phi, e_theta, e_psi ]
// with e the Euler-angle tracking error (rad), omega the body rates (rad/s), u = [L M N]
// the body torques (N m, Eq. 30).
// SDC form (Eqs. 27-29):
//   F(x) = [ 0  0               I3 ]        B = [ 0       ]
//          [ 0  -I^-1 Omega I   0  ]            [ I(t)^-1 ]
//          [ 0  S(gamma)        0  ]            [ 0       ]
// Omega = [omega x] (Eq. 22), I(t) the inertia (supplied each cycle), gamma = [phi theta
// psi] the *sensed* attitude (3-2-1 sequence) used only inside S(gamma) of Eq. 24:
//   S = [ 1  tan(th) sin(ph)  tan(th) cos(ph) ;  0  cos(ph)  -sin(ph) ;
//         0  sin(ph)/cos(th)  cos(ph)/cos(th) ].
//
// Input weighting (Sec. IV): R(t) is scheduled with the inertia, R(t)^-1 = I(t) G_w I(t),
// so that B R^-1 B^T = blockdiag(0, G_w, 0) = G is constant and
//   u = -R^-1 B^T P x = -I(t) G_w (P x)_omega .
// The model is therefore a ScheduledGModel (sdc_model.hpp): T0 is constant, g~ = 0.
//
// Singularity guard (deviation from the paper, DESIGN §5): S has tan(theta) and
// 1/cos(theta), infinite at the vertical launch attitude theta = 90 deg. The paper relies
// on eps_i(t) ~ 0 early; with a_i = 0.01 that alone does not bound eps*tan(theta). Here
// S is evaluated with cos(theta) replaced by sign(cos theta) * max(|cos theta|,
// cos(pitch_guard)) (sign(0) = +1), i.e. |tan theta| <= tan(pitch_guard) and
// |1/cos theta| <= 1/cos(pitch_guard). The guard is continuous, exact for
// |theta| <= pitch_guard, and makes F(x) bounded for every sensed attitude, so a launch
// at exactly 90 deg gives finite, bounded torques (tested). Default guard 88 deg: at 88 deg
// the two-term series still converges with eps = 1 (it diverges near 89.9 deg).
//
// Error angles (deviation from the paper, DESIGN §5): at a vertical launch roll and yaw
// are individually undefined (gimbal lock), so differences of extracted Euler angles
// jump. rlv_error_angles() forms e from the error rotation q_c^-1 (x) q_s instead (3-2-1
// angles of the sensed body frame relative to the commanded one), wrapped to (-pi, pi].
// It is small and continuous near lock. To first order it equals S(gamma)^-1 (gamma_s -
// gamma_c) (body-axis small angles), which is gamma_s - gamma_c only where S ~ I (phi, theta
// near 0); near vertical a yaw difference appears mostly as a roll error.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <numbers>
#include <vector>

#include "thetad/sdc_model.hpp"
#include "thetad/theta_d.hpp"

namespace thetad {

/// The paper's RLV attitude model (see the file comment). Per-cycle data: inertia and
/// sensed attitude, set before each controller call. All member functions noexcept.
class RlvAttitudeModel : public SdcTypes<9, 3> {
 public:
  /// Default pitch guard, 88 deg (see the file comment).
  static constexpr double kDefaultPitchGuard = 88.0 * std::numbers::pi / 180.0;

  /// g_omega: the constant 3x3 block G_w of G = B R^-1 B^T (symmetric > 0);
  /// pitch_guard: in (0, pi/2) rad. Inertia starts as identity, attitude as zero.
  /// @throws std::invalid_argument if g_omega is non-finite, not symmetric or not
  ///   positive definite, or pitch_guard is outside (0, pi/2).
  explicit RlvAttitudeModel(const Eigen::Matrix3d& g_omega,
                            double pitch_guard = kDefaultPitchGuard);

  /// Sets I(t) (body-axis inertia, symmetric > 0; not checked on this noexcept path --
  /// a singular or non-finite I gives non-finite F/B and the controllers report it).
  void set_inertia(const Eigen::Matrix3d& inertia) noexcept;
  /// Sets the sensed attitude gamma = [phi theta psi] (rad, 3-2-1) used inside S(gamma).
  void set_sensed_attitude(const Eigen::Vector3d& euler_rad) noexcept { attitude_ = euler_rad; }

  [[nodiscard]] int states() const noexcept { return 9; }
  [[nodiscard]] int inputs() const noexcept { return 3; }

  /// F(x) of Eq. (28) at the current inertia and sensed attitude (S guarded).
  void F(const StateVector& x, double t, StateMatrix& F) const noexcept;
  /// B of Eq. (29): [0; I(t)^-1; 0].
  void B(const StateVector& x, double t, InputMatrix& B) const noexcept;
  /// G = B R(t)^-1 B^T = blockdiag(0, G_w, 0) (constant).
  void G(StateMatrix& G) const noexcept;
  /// u = -R(t)^-1 B^T lambda = -I(t) G_w lambda_omega.
  void input_from_costate(const StateVector& x, double t, const StateVector& lambda,
                          InputVector& u) const noexcept;
  /// Structure hook (DeclaresFVariation, sdc_model.hpp): F varies only in rows 3..8
  /// (omega, Euler errors) x columns 3..5 (omega): -I^-1 Omega I and S(gamma); the rest of
  /// F (the zero columns of the integral states, [I3; 0; 0] in columns 6..8) is constant.
  /// With omega0 = 0, A~ = F(x,t) - A0 is therefore nonzero only in that 6x3 block.
  [[nodiscard]] SdcVariation f_variation() const { return {{3, 4, 5, 6, 7, 8}, {3, 4, 5}}; }

  /// S(gamma) of Eq. (24) with the pitch guard (see the file comment).
  [[nodiscard]] static Eigen::Matrix3d euler_rate_matrix(const Eigen::Vector3d& euler_rad,
                                                         double pitch_guard) noexcept;

  [[nodiscard]] const Eigen::Matrix3d& inertia() const noexcept { return inertia_; }
  [[nodiscard]] const Eigen::Vector3d& sensed_attitude() const noexcept { return attitude_; }
  [[nodiscard]] const Eigen::Matrix3d& g_omega() const noexcept { return g_omega_; }
  [[nodiscard]] double pitch_guard() const noexcept { return pitch_guard_; }

 private:
  Eigen::Matrix3d g_omega_;
  double pitch_guard_;
  Eigen::Matrix3d inertia_ = Eigen::Matrix3d::Identity();
  Eigen::Matrix3d inertia_inv_ = Eigen::Matrix3d::Identity();
  Eigen::Vector3d attitude_ = Eigen::Vector3d::Zero();
};

/// Assembles x of Eqs. (25-26) from its three blocks.
[[nodiscard]] Eigen::Matrix<double, 9, 1> rlv_state(const Eigen::Vector3d& integral_error,
                                                    const Eigen::Vector3d& omega,
                                                    const Eigen::Vector3d& error) noexcept;

/// Unit quaternion of the 3-2-1 Euler angles [phi theta psi] (rad): q = qz(psi) qy(theta)
/// qx(phi), rotating body to reference axes.
[[nodiscard]] Eigen::Quaterniond euler321_to_quaternion(const Eigen::Vector3d& euler_rad) noexcept;
/// 3-2-1 Euler angles [phi theta psi] of a rotation, phi, psi in (-pi, pi], theta in
/// [-pi/2, pi/2].
[[nodiscard]] Eigen::Vector3d quaternion_to_euler321(const Eigen::Quaterniond& q) noexcept;

/// Euler tracking error e from the error rotation q_c^-1 (x) q_s (3-2-1 angles, each
/// wrapped to (-pi, pi]); see the file comment for why and what it equals to first order.
[[nodiscard]] Eigen::Vector3d rlv_error_angles(const Eigen::Vector3d& euler_sensed,
                                               const Eigen::Vector3d& euler_cmd) noexcept;

/// The theta-D parameters of the RLV design (DESIGN §5); one set for all scenarios.
struct RlvDesignParameters {
  /// x0 of Eq. (31): attitude [phi0 theta0 psi0] (rad); omega0 = 0. A0 = F(x0).
  Eigen::Vector3d attitude0 = Eigen::Vector3d(0.0, 85.0 * std::numbers::pi / 180.0, 0.0);
  /// diag(Q), order of x (Eq. 37 recovered).
  Eigen::Matrix<double, 9, 1> q_diag =
      (Eigen::Matrix<double, 9, 1>() << 150, 150, 150, 0.01, 0.01, 0.01, 1e3, 1e4, 1e5).finished();
  /// G_w, the omega block of the constant G = B R^-1 B^T.
  Eigen::Matrix3d g_omega =
      (Eigen::Matrix3d() << 1e-2, 0, -5.3e-5, 0, 1e-3, 0, -5.3e-5, 0, 1e-4).finished();
  int terms = 2;                          ///< K
  std::vector<double> k{1.0, 1.0};        ///< k_i (Eq. 20)
  std::vector<double> a{0.01, 0.01};      ///< a_i (Eq. 20), 1/s
  double pitch_guard = RlvAttitudeModel::kDefaultPitchGuard;  ///< rad, in (0, pi/2)
  /// CARE options for T0 (and the SDRE reference): SB02MD-style Hamiltonian scaling. The
  /// RLV's Q spans 7 orders of magnitude; scaling lowers the Schur residual ~1e-8 -> ~1e-12.
  bool care_scaling = true;
  int t0_refinement_steps = 2;  ///< Newton-Kleinman steps on T0 (ThetaDDesign), >= 0

  /// @throws std::invalid_argument naming the field: non-finite entries, q_diag < 0,
  ///   g_omega not symmetric positive definite, |theta0| >= pitch_guard (A0 must lie
  ///   inside the guarded region), pitch_guard outside (0, pi/2), terms < 0, k/a sizes,
  ///   a_i < 0, t0_refinement_steps < 0.
  void validate() const;
};

/// The RLV model with the design's G_w and pitch guard (inertia identity, attitude 0).
[[nodiscard]] RlvAttitudeModel make_rlv_model(const RlvDesignParameters& params);

/// The ScheduledG ThetaDDesign of the parameters: Q = diag(q_diag), A0 = F(x0) at
/// attitude0 with omega0 = 0 (independent of the inertia), K, k, a, care_scaling,
/// t0_refinement_steps.
/// @throws std::invalid_argument via params.validate().
[[nodiscard]] ThetaDDesign<9, 3> make_rlv_design(const RlvDesignParameters& params);

// Instantiated once in core/src/rlv_model.cpp: the many TUs that use the RLV controller
// (CLI, verify/, tests, benchmarks) do not re-instantiate it (compile time).
extern template struct ThetaDDesign<9, 3>;
extern template class ThetaDController<RlvAttitudeModel>;

}  // namespace thetad
