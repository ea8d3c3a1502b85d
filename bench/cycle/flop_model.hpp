// Flop count of one θ-D control cycle *as implemented* in core/include/thetad/theta_d.hpp
// (ThetaDController::series + control) and lyapunov_operator.hpp (solve), counting a
// multiply-add as 2 flops. Two variants, matching the two online paths:
//  * general (exploit_structure = false, or a model without structure): every product at
//    its full dense size;
//  * structured (the RLV by default; ThetaDStructure): T_{i-1} A~ as T(:, r) A~(r, c),
//    T_j G0 T_k as Z_j G0(s,s) Z_k^T, T_1 straight from vec(A~(r, c)) through the map
//    L_h^-1(:, J_c) M precomposed at synthesis (when |r||c| < |J_c|; else from the |J_c|
//    nonzero vech entries of W_1), and in
//    control() only the |J_s| vech rows of T_K and the rows s of P x.
// Not counted: the model's F(x,t) evaluation (S(γ) trigonometry, I⁻¹ΩI), ε_i's exp, the
// gathers/scatters and the finiteness checks -- so the GFLOP/s derived from this count is a
// slight underestimate. If theta_d.hpp's recursion changes, this model must change with it.
#pragma once

#include <cstdint>

namespace thetad::bench {

struct ThetaDFlopModel {
  int n;                 // states
  int m;                 // inputs
  int terms;             // K
  bool scheduled_g;      // ScheduledG (RLV: g~ = 0) or ConstantR
  bool has_gt = false;   // ConstantR with B(x) != g0 (adds the M1/M2 sums)
  // structured path (ScheduledG, g~ = 0 only): |r|, |c| of the F block, |s| of the G0
  // support; 0 = the general path
  int block_rows = 0, block_cols = 0, support = 0;

  /// The RLV's structured path: r = 3..8, c = s = omega (theta_d.hpp, rlv_model.hpp).
  [[nodiscard]] static ThetaDFlopModel rlv_structured(int K) noexcept { return {9, 3, K, true, false, 6, 3, 3}; }

  [[nodiscard]] bool structured() const noexcept { return scheduled_g && support > 0; }
  /// Number of vech entries (i <= j) touching a set of k indices out of n.
  [[nodiscard]] std::uint64_t touching(int k) const noexcept {
    const std::uint64_t nv = static_cast<std::uint64_t>(n) * (n + 1) / 2;
    const std::uint64_t o = static_cast<std::uint64_t>(n - k);
    return nv - o * (o + 1) / 2;
  }

  [[nodiscard]] std::uint64_t lyapunov_solve() const noexcept {
    const std::uint64_t nv = static_cast<std::uint64_t>(n) * (n + 1) / 2;
    return 2 * nv * nv;  // one dense (nv×nv)·nv product
  }
  [[nodiscard]] std::uint64_t cycle() const noexcept { return structured() ? cycle_structured() : cycle_general(); }

  [[nodiscard]] std::uint64_t cycle_structured() const noexcept {
    const std::uint64_t N = static_cast<std::uint64_t>(n), r = static_cast<std::uint64_t>(block_rows),
                        c = static_cast<std::uint64_t>(block_cols), S = static_cast<std::uint64_t>(support);
    const std::uint64_t nv = N * (N + 1) / 2, jc = touching(block_cols), js = touching(support);
    std::uint64_t f = 0;
    if (terms > 0) f += r * c;                    // A~(r, c) = F(r, c) - A0(r, c)
    for (int i = 1; i <= terms; ++i) {
      const std::uint64_t ui = static_cast<std::uint64_t>(i);
      const bool last = i == terms;
      const bool precomposed = i == 1 && r * c < jc;  // vech(T_1) = eps_1 C_1 vec(A~(r, c))
      if (!precomposed) f += 2 * N * r * c + 2 * N * c;  // Y(:, c) = T(:, r) A~(r, c); W -= Y + Y^T
      f += (ui - 1) * (2 * N * S * S + 2 * N * N * S);  // sum_j Z_j G_s Z_{i-j}^T
      const std::uint64_t rows = last ? js : nv, cols = i == 1 ? (precomposed ? r * c : jc) : nv;
      f += 2 * rows * cols + rows;                // L_h^-1 block times w, times eps_i
    }
    f += static_cast<std::uint64_t>(terms + 1) * 2 * N * S;  // lambda(s) = sum_i T_i(s, :) x
    f += 4 * 9;                                   // u = -I G_w lambda_omega
    return f;
  }

  [[nodiscard]] std::uint64_t cycle_general() const noexcept {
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
