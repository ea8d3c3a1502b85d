// Sign-function and Newton–Kleinman CARE agree with the Schur method to ≤ 1e-8 relative on
// seeded random stabilizable systems, n = 2..20 (5 seeds each); the allocation-free
// Bartels–Stewart solver reaches roundoff residuals, n = 1..20. Dynamic-size solvers (one
// instantiation; the fixed-size paths are exercised by the RLV and failure-path tests).
#include "random_systems.hpp"

TEST(SignCare, AgreesWithSchurTo1e8OnRandomSystemsN2To20) {
  for (int n = 2; n <= 20; ++n) thetad::test::check_sign_agrees_with_schur(n);
}
TEST(NewtonKleinman, WarmStartAgreesWithSchurTo1e8OnRandomSystemsN2To20) {
  for (int n = 2; n <= 20; ++n) thetad::test::check_newton_kleinman_agrees_with_schur(n);
}
TEST(BartelsStewart, ResidualAtRoundoffOnRandomHurwitzN1To20) {
  for (int n = 1; n <= 20; ++n) thetad::test::check_bartels_stewart_residual(n);
}
