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
  return (result.ok() && err < 1e-12) ? 0 : 1;
}
