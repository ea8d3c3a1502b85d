// Flop count of one θ-D control cycle *as implemented* in core/include/thetad/theta_d.hpp
// (ThetaDController::series + control) and lyapunov_operator.hpp (solve), counting a
// multiply-add as 2 flops and every dense product at its full size (the implementation
// uses dense Eigen products; no structure of Ã is exploited there). Not counted: the
// model's F(x,t) evaluation (S(γ) trigonometry, I⁻¹ΩI), ε_i's exp and the finiteness
// checks -- so the GFLOP/s derived from this count is a slight underestimate.
// If theta_d.hpp's recursion changes, this model must change with it.
#pragma once

#include <cstdint>

namespace thetad::bench {

struct ThetaDFlopModel {
  int n;                 // states
  int m;                 // inputs
  int terms;             // K
  bool scheduled_g;      // ScheduledG (RLV: g~ = 0) or ConstantR
  bool has_gt = false;   // ConstantR with B(x) != g0 (adds the M1/M2 sums)

  [[nodiscard]] std::uint64_t lyapunov_solve() const noexcept {
    const std::uint64_t nv = static_cast<std::uint64_t>(n) * (n + 1) / 2;
    return 2 * nv * nv;  // one dense (nv×nv)·nv product
  }
  [[nodiscard]] std::uint64_t cycle() const noexcept {
    const std::uint64_t N = static_cast<std::uint64_t>(n), Mm = static_cast<std::uint64_t>(m);
    const std::uint64_t n2 = N * N, n3 = N * N * N;
    std::uint64_t f = 0;
    if (terms > 0) {
      f += n2;                                   // A~ = F - A0
      if (!scheduled_g) {
        f += N * Mm;                             // g~ = B - g0
        if (has_gt) f += 2 * n2 * Mm + n2 + 2 * N * Mm * Mm + 2 * n2 * Mm;  // M1, M2
      }
    }
    for (int i = 1; i <= terms; ++i) {
      const std::uint64_t ui = static_cast<std::uint64_t>(i);
      f += 2 * n3 + 2 * n2;                      // T_{i-1} A~, W = -(Y + Y^T)
      if (has_gt) f += ui * 4 * n3 + (ui >= 2 ? (ui - 1) * 4 * n3 : 0);  // M1, M2 sums
      f += (ui - 1) * 4 * n3;                    // sum_{j=1}^{i-1} T_j G0 T_{i-j}
      f += n2;                                   // eps_i W
      f += lyapunov_solve();
    }
    f += static_cast<std::uint64_t>(terms + 1) * 2 * n2;  // lambda = sum_i T_i x
    f += scheduled_g ? 4 * 9 : 2 * N * Mm + 2 * Mm * Mm;  // input map
    return f;
  }
};

}  // namespace thetad::bench
