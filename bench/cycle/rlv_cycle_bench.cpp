// Per-control-cycle cost on the paper's RLV (n = 9, m = 3) at three ascent states, every
// law side by side in one run (STYLE habit 8): θ-D K = 1, 2, 3 (structured online path)
// and K = 2 on the general dense path; LQR with T0 only (θ-D with
// K = 0, the floor of any feedback law); SDRE by the Schur method (the reference), by the
// matrix sign function, by Newton–Kleinman warm-started from the previous cycle; the CARE
// solve alone; one Lyapunov-operator solve alone; and the machine's peak throughput.
//
// Each iteration is one control cycle: set the model's per-cycle data (inertia, sensed
// attitude) and call control(x, t, u). Iterations walk a 64-cycle 50 Hz stretch of the
// ascent forward and back (ascent.hpp), so warm starts are one control period old.
// Names: rlv/<law>/<state>; counters: allocs_per_cycle (θ-D must be 0), flops_per_cycle
// and flop_rate for θ-D/LQR/Lyapunov (flop_model.hpp), NK's steps and fallbacks per cycle.
#include "thetad/lapack_backend.hpp"
#include <benchmark/benchmark.h>

#include <cstdio>
#include <string>
#include <vector>

#include "ascent.hpp"
#include "bench_common.hpp"
#include "flop_model.hpp"
#include "thetad/care.hpp"
#include "thetad/lyapunov_operator.hpp"
#include "thetad/reference/sdre.hpp"
#include "thetad/reference/sdre_variants.hpp"
#include "thetad/rlv_model.hpp"
#include "thetad/theta_d.hpp"

namespace {

using thetad::RlvAttitudeModel;
using thetad::bench::AscentSample;
using Sequence = std::array<AscentSample, 2 * thetad::bench::kCycles>;

thetad::RlvDesignParameters params_with_terms(int K) {
  thetad::RlvDesignParameters p;
  p.terms = K;
  p.k.assign(static_cast<std::size_t>(K), 1.0);   // paper: k_i = 1, a_i = 0.01 (docs/design.md §5)
  p.a.assign(static_cast<std::size_t>(K), 0.01);
  return p;
}

template <class Controller>
void run_cycles(benchmark::State& state, Controller& c, const Sequence& seq) {
  RlvAttitudeModel::InputVector u = RlvAttitudeModel::InputVector::Zero();
  std::size_t k = 0;
  int bad = 0;
  // One untimed pass: the first call of NK is its cold (Schur) start.
  for (const auto& s : seq) {
    c.model().set_inertia(s.inertia);
    c.model().set_sensed_attitude(s.sensed_attitude);
    bad += c.control(s.x, s.t, u) != thetad::ControlStatus::Ok;
  }
  thetad::bench::CycleSamples samples;
  const thetad::bench::AllocationScope allocs;
  for (auto _ : state) {
    const AscentSample& s = seq[k];
    k = (k + 1 == seq.size()) ? 0 : k + 1;
    const auto t0 = thetad::bench::CycleSamples::Clock::now();
    c.model().set_inertia(s.inertia);
    c.model().set_sensed_attitude(s.sensed_attitude);
    bad += c.control(s.x, s.t, u) != thetad::ControlStatus::Ok;
    benchmark::DoNotOptimize(u.data());
    benchmark::ClobberMemory();
    samples.add(state, t0, thetad::bench::CycleSamples::Clock::now());
  }
  allocs.finish(state);
  samples.finish(state);
  if (bad != 0) state.SkipWithError(("control status not Ok in " + std::to_string(bad) + " cycles").c_str());
}

// structured = the default online path (RLV structure exploited); false = the general dense
// recursion (exploit_structure = false), same u to rounding (verify/tests/theta_d/structure_test.cpp).
void bm_theta_d(benchmark::State& state, int K, double t0, bool structured = true) {
  const auto p = params_with_terms(K);
  auto design = thetad::make_rlv_design(p);
  design.exploit_structure = structured;
  thetad::ThetaDController<RlvAttitudeModel> c(thetad::make_rlv_model(p), design);
  const Sequence seq = thetad::bench::cycle_sequence(t0);
  run_cycles(state, c, seq);
  const bool s = c.structure().costate_rows;  // K = 0 has no series: the general count applies
  const auto model = s ? thetad::bench::ThetaDFlopModel::rlv_structured(K) : thetad::bench::ThetaDFlopModel{9, 3, K, true};
  thetad::bench::report_flops(state, model.cycle());
}

void bm_sdre_schur(benchmark::State& state, double t0) {
  const auto p = params_with_terms(2);
  thetad::reference::SdreController<RlvAttitudeModel> c(thetad::make_rlv_model(p), thetad::make_rlv_design(p));
  const Sequence seq = thetad::bench::cycle_sequence(t0);
  run_cycles(state, c, seq);
}

void bm_sdre_sign(benchmark::State& state, double t0) {
  const auto p = params_with_terms(2);
  thetad::reference::SdreSignController<RlvAttitudeModel> c(thetad::make_rlv_model(p), thetad::make_rlv_design(p));
  const Sequence seq = thetad::bench::cycle_sequence(t0);
  run_cycles(state, c, seq);
}

void bm_sdre_nk(benchmark::State& state, double t0) {
  const auto p = params_with_terms(2);
  thetad::reference::SdreNewtonKleinmanController<RlvAttitudeModel> c(thetad::make_rlv_model(p),
                                                                      thetad::make_rlv_design(p));
  const Sequence seq = thetad::bench::cycle_sequence(t0);
  const auto before = c.solver().counters();
  run_cycles(state, c, seq);
  const auto& after = c.solver().counters();
  const double cycles = static_cast<double>(after.solves - before.solves);
  if (cycles > 0) {
    state.counters["nk_steps_per_cycle"] = static_cast<double>(after.newton_steps - before.newton_steps) / cycles;
    state.counters["nk_fallbacks_per_cycle"] =
        static_cast<double>(after.fallbacks() + after.no_warm_start - before.fallbacks() - before.no_warm_start) /
        cycles;
  }
}

// The online CARE alone: CareSolver<9>::solve_g(F(x,t), G, Q) (what SDRE Schur adds over
// forming F and u).
void bm_care_alone(benchmark::State& state, double t0) {
  const auto p = params_with_terms(2);
  auto model = thetad::make_rlv_model(p);
  const auto design = thetad::make_rlv_design(p);
  const Sequence seq = thetad::bench::cycle_sequence(t0);
  std::vector<RlvAttitudeModel::StateMatrix> F(seq.size());
  for (std::size_t i = 0; i < seq.size(); ++i) {
    model.set_inertia(seq[i].inertia);
    model.set_sensed_attitude(seq[i].sensed_attitude);
    model.F(seq[i].x, seq[i].t, F[i]);
  }
  RlvAttitudeModel::StateMatrix G;
  model.G(G);
  thetad::CareSolver<9> care;
  std::size_t k = 0;
  int bad = 0;
  thetad::bench::CycleSamples samples;
  const thetad::bench::AllocationScope allocs;
  for (auto _ : state) {
    const auto t0 = thetad::bench::CycleSamples::Clock::now();
    const auto& r = care.solve_g(F[k], G, design.Q);
    bad += !r.ok();
    benchmark::DoNotOptimize(r.X.data());
    samples.add(state, t0, thetad::bench::CycleSamples::Clock::now());
    k = (k + 1 == F.size()) ? 0 : k + 1;
  }
  allocs.finish(state);
  samples.finish(state);
  if (bad != 0) state.SkipWithError("CARE failed");
}

// One LyapunovOperator<9>::solve (the θ-D online workhorse), on the W of a θ-D term.
void bm_lyapunov_alone(benchmark::State& state) {
  const auto p = params_with_terms(2);
  thetad::ThetaDController<RlvAttitudeModel> c(thetad::make_rlv_model(p), thetad::make_rlv_design(p));
  const auto& L = c.lyapunov_operator();
  RlvAttitudeModel::StateMatrix W = L.apply(c.T0()), T;
  thetad::bench::CycleSamples samples;
  const thetad::bench::AllocationScope allocs;
  for (auto _ : state) {
    const auto t0 = thetad::bench::CycleSamples::Clock::now();
    L.solve(W, T);
    benchmark::DoNotOptimize(T.data());
    benchmark::ClobberMemory();
    samples.add(state, t0, thetad::bench::CycleSamples::Clock::now());
  }
  allocs.finish(state);
  samples.finish(state);
  thetad::bench::report_flops(state, thetad::bench::ThetaDFlopModel{9, 3, 1, true}.lyapunov_solve());
}

void register_all() {
  for (const auto& pt : thetad::bench::kAscentPoints) {
    const std::string st = pt.name;
    const double t0 = pt.t;
    for (int K = 1; K <= 3; ++K)
      benchmark::RegisterBenchmark(("rlv/theta_d_k" + std::to_string(K) + "/" + st).c_str(),
                                   [K, t0](benchmark::State& s) { bm_theta_d(s, K, t0); })
          ->UseManualTime();
    benchmark::RegisterBenchmark(("rlv/theta_d_k2_general/" + st).c_str(),
                                 [t0](benchmark::State& s) { bm_theta_d(s, 2, t0, false); })
        ->UseManualTime();
    benchmark::RegisterBenchmark(("rlv/lqr_t0/" + st).c_str(), [t0](benchmark::State& s) { bm_theta_d(s, 0, t0); })->UseManualTime();
    benchmark::RegisterBenchmark(("rlv/sdre_schur/" + st).c_str(), [t0](benchmark::State& s) { bm_sdre_schur(s, t0); })->UseManualTime();
    benchmark::RegisterBenchmark(("rlv/sdre_sign/" + st).c_str(), [t0](benchmark::State& s) { bm_sdre_sign(s, t0); })->UseManualTime();
    benchmark::RegisterBenchmark(("rlv/sdre_nk_warm/" + st).c_str(), [t0](benchmark::State& s) { bm_sdre_nk(s, t0); })->UseManualTime();
    benchmark::RegisterBenchmark(("rlv/care_schur_alone/" + st).c_str(), [t0](benchmark::State& s) { bm_care_alone(s, t0); })->UseManualTime();
  }
  benchmark::RegisterBenchmark("rlv/lyapunov_operator_solve/any", bm_lyapunov_alone)->UseManualTime();
  thetad::bench::register_peak_benchmarks();
}

}  // namespace

int main(int argc, char** argv) {
  // As the tool does (verify/cli/main.cpp): one BLAS thread per call; the loaded library goes
  // into the JSON context, since per-cycle SDRE times depend on it (bench/report).
  thetad::limit_lapack_threads(1);
  benchmark::AddCustomContext("lapack", thetad::describe(thetad::loaded_lapack_backend()));
  benchmark::AddCustomContext("lapack_family", thetad::loaded_lapack_backend().family);
  register_all();
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
