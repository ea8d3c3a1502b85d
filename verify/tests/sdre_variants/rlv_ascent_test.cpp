// The SDRE variants agree with the Schur-method SDRE (SdreController) to ≤ 1e-8 relative in P
// at every 50 Hz cycle of a synthetic RLV ascent (θ from 90° to ~23°, see verify/tests/support/rlv_ascent.hpp), and
// Newton–Kleinman, warm-started from the previous cycle, needs the Schur fallback only for
// its cold start.
#include <gtest/gtest.h>

#include <iostream>

#include "../care/care_condition.hpp"
#include "rlv_ascent.hpp"
#include "tolerance.hpp"
#include "thetad/reference/sdre.hpp"
#include "thetad/reference/sdre_variants.hpp"
#include "thetad/rlv_model.hpp"

namespace {

using thetad::ControlStatus;
using thetad::RlvAttitudeModel;
using Schur = thetad::reference::SdreController<RlvAttitudeModel>;
using Sign = thetad::reference::SdreSignController<RlvAttitudeModel>;
using Nk = thetad::reference::SdreNewtonKleinmanController<RlvAttitudeModel>;

// Agreement per cycle follows that cycle's conditioning: two backward-stable CARE
// solvers are within 2 n eps kappa (care_condition.hpp); k = 4n = 36 (2x for the first-
// order estimate), capped at the 1e-8.
double agreement(double kappa) { return std::min(1e-8, thetad::test::tol::bound(36.0, kappa)); }
constexpr double kControlPeriod = 0.02;  // 50 Hz
constexpr double kAscentEnd = 187.5;     // s, main-engine cutoff

TEST(SdreVariants, AgreeWithSchurTo1e8AlongRlvAscentAndNewtonKleinmanFallsBackOnlyAtColdStart) {
  const thetad::RlvDesignParameters params;
  const auto model = thetad::make_rlv_model(params);
  const auto design = thetad::make_rlv_design(params);
  Schur schur(model, design);
  Sign sign(model, design);
  Nk nk(model, design);
  double worst_sign = 0.0, worst_nk = 0.0, worst_t_sign = 0.0, worst_t_nk = 0.0;
  thetad::test::tol::RatioTracker sign_ratio("sign vs Schur P"), nk_ratio("NK vs Schur P");
  int cycles = 0;
  for (double t = 0.0; t <= kAscentEnd; t += kControlPeriod, ++cycles) {
    const auto s = thetad::test::ascent_sample(t);
    apply_sample(schur, s);
    apply_sample(sign, s);
    apply_sample(nk, s);
    RlvAttitudeModel::StateMatrix P_ref = RlvAttitudeModel::StateMatrix::Zero(), P_sign = P_ref, P_nk = P_ref;
    ASSERT_EQ(schur.gain(s.x, t, P_ref), ControlStatus::Ok) << "t=" << t;
    ASSERT_EQ(sign.gain(s.x, t, P_sign), ControlStatus::Ok) << "t=" << t;
    ASSERT_EQ(nk.gain(s.x, t, P_nk), ControlStatus::Ok) << "t=" << t;
    const double ds = (P_sign - P_ref).norm() / P_ref.norm();
    const double dn = (P_nk - P_ref).norm() / P_ref.norm();
    RlvAttitudeModel::StateMatrix F, G;
    schur.model().F(s.x, t, F);
    schur.model().G(G);
    const double bound = agreement(thetad::test::care_condition(F, G, design.Q, P_ref));
    EXPECT_TRUE(sign_ratio.add(ds, bound)) << "t=" << t;
    EXPECT_TRUE(nk_ratio.add(dn, bound)) << "t=" << t;
    if (ds > worst_sign) { worst_sign = ds; worst_t_sign = t; }
    if (dn > worst_nk) { worst_nk = dn; worst_t_nk = t; }
    // The controls agree as well, every 10th cycle: u = -I Gw (P x)_w, so a P error dP
    // moves u by at most ||I Gw|| ||dP|| ||x|| (u itself can be much smaller: cancellation).
    if (cycles % 10 == 0) {
      RlvAttitudeModel::InputVector u_ref = RlvAttitudeModel::InputVector::Zero(), u_nk = u_ref;
      ASSERT_EQ(schur.control(s.x, t, u_ref), ControlStatus::Ok);
      ASSERT_EQ(nk.control(s.x, t, u_nk), ControlStatus::Ok);
      const double scale = (s.inertia * params.g_omega).norm() * P_ref.norm() * s.x.norm();
      EXPECT_LE((u_nk - u_ref).norm(), 1e-8 * scale) << "t=" << t;  // the cap, as P
    }
  }
  const auto& c = nk.solver().counters();
  std::cout << "ascent cycles " << cycles << ": worst rel. diff sign " << worst_sign << " (t=" << worst_t_sign
            << "), NK " << worst_nk << " (t=" << worst_t_nk << "); NK solves " << c.solves
            << ", converged " << c.converged << ", mean steps "
            << static_cast<double>(c.newton_steps) / static_cast<double>(c.converged)
            << ", fallbacks: cold start " << c.no_warm_start << ", not stabilizing " << c.not_stabilizing
            << ", not converged " << c.not_converged << ", Lyapunov failed " << c.lyapunov_failed << "\n";
  ::testing::Test::RecordProperty("nk_fallbacks", static_cast<int>(c.fallbacks()));
  ::testing::Test::RecordProperty("nk_mean_steps_x100",
                                  static_cast<int>(100.0 * static_cast<double>(c.newton_steps) /
                                                   static_cast<double>(c.converged)));
  std::cout << sign_ratio.summary() << "\n" << nk_ratio.summary() << "\n";
  EXPECT_EQ(c.no_warm_start, 1u);
  EXPECT_EQ(c.fallbacks(), 0u);
}

}  // namespace
