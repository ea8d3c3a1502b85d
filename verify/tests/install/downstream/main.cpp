// Downstream consumer of an installed thetad: solves the double-integrator CARE
// through the umbrella header and checks it against the analytic solution
// X = [[sqrt(3), 1], [1, sqrt(3)]] (A = [0 1; 0 0], B = [0; 1], Q = I, R = 1).
#include <thetad/thetad.hpp>

#include <cmath>
#include <cstdio>

int main() {
  Eigen::Matrix2d A;
  A << 0, 1, 0, 0;
  Eigen::Matrix<double, 2, 1> B(0.0, 1.0);
  const Eigen::Matrix2d Q = Eigen::Matrix2d::Identity();
  const Eigen::Matrix<double, 1, 1> R = Eigen::Matrix<double, 1, 1>::Identity();
  const auto result = thetad::solve_care(A, B, Q, R);
  Eigen::Matrix2d exact;
  exact << std::sqrt(3.0), 1.0, 1.0, std::sqrt(3.0);
  const double err = (Eigen::Matrix2d(result.X) - exact).norm() / exact.norm();
  std::printf("downstream: status=%s relative error vs analytic X = %.3e\n", thetad::to_string(result.status), err);
  // Bound: n eps kappa with k = 2 (a backward-stable solve is within n eps kappa of X;
  // kappa = ||Om^-1|| (||Q|| + 2 ||A|| ||X|| + ||G|| ||X||^2) / ||X||, Om(Z) = Acl^T Z + Z Acl,
  // ||Om^-1||_2 = ||P||_2 with Acl^T P + P Acl = -I; spectral norms via Frobenius upper bounds).
  const Eigen::Matrix2d Acl = A - B * B.transpose() * exact;
  const Eigen::Matrix2d P = thetad::solve_lyapunov(Acl, Eigen::Matrix2d(-Eigen::Matrix2d::Identity()));
  const double kappa = P.norm() * (Q.norm() + 2.0 * A.norm() * exact.norm() + exact.norm() * exact.norm()) / exact.norm();
  const double bound = 2.0 * 2.0 * 2.220446049250313e-16 * kappa;
  std::printf("downstream: bound 2 n eps kappa = %.3e (kappa %.2f)\n", bound, kappa);
  return (result.ok() && err <= bound) ? 0 : 1;
}
