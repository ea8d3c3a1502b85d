// Scaling family: per-cycle cost of θ-D (K = 2) against SDRE by the Schur method on seeded
// random SDC systems, n = 4, 8, 16, 32, 64, m = ceil(n/3), side by side in one run. θ-D runs
// with both Lyapunov-operator methods: the dense vech inverse (default; O(n^4) per solve)
// and the precomputed-Schur Bartels-Stewart path (LyapunovMethod::Schur; O(n^3)).
// The model: F(x) = A0 + tanh(wᵀx)·D (a state-dependent perturbation of a random A0, D of
// norm ~0.1·‖A0‖, so the θ-D series converges), B = g0 constant (g~ = 0), constant R = I,
// Q = I. Both laws use dynamic-size Eigen storage at every n (one code path for the whole
// family); bench/report fits the exponent of time ∝ n^p.
// Names: scaling/<law>/<n>; counters as in rlv_cycle_bench.cpp.
#include "thetad/lapack_backend.hpp"
#include <benchmark/benchmark.h>

#include <Eigen/Dense>

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "bench_common.hpp"
#include "flop_model.hpp"
#include "thetad/reference/sdre.hpp"
#include "thetad/theta_d.hpp"

namespace {

struct RandomSdcModel : thetad::SdcTypes<Eigen::Dynamic, Eigen::Dynamic> {
  int n = 0, m = 0;
  Eigen::MatrixXd A0, D, B0;
  Eigen::VectorXd w;
  int states() const noexcept { return n; }
  int inputs() const noexcept { return m; }
  void F(const StateVector& x, double, StateMatrix& F) const noexcept {
    const double s = std::tanh(w.dot(x));
    F = A0;
    F += s * D;
  }
  void B(const StateVector&, double, InputMatrix& B) const noexcept { B = B0; }
};

RandomSdcModel make_model(int n) {
  std::mt19937_64 rng(4242u + static_cast<unsigned>(n));
  std::normal_distribution<double> nd;
  RandomSdcModel model;
  model.n = n;
  model.m = (n + 2) / 3;
  model.A0 = Eigen::MatrixXd::NullaryExpr(n, n, [&] { return nd(rng); }) / std::sqrt(double(n));
  model.D = Eigen::MatrixXd::NullaryExpr(n, n, [&] { return nd(rng); }) * (0.1 / std::sqrt(double(n)));
  model.B0 = Eigen::MatrixXd::NullaryExpr(n, model.m, [&] { return nd(rng); });
  model.w = Eigen::VectorXd::NullaryExpr(n, [&] { return nd(rng); });
  return model;
}

thetad::ThetaDDesign<Eigen::Dynamic, Eigen::Dynamic> make_design(const RandomSdcModel& model, int K) {
  thetad::ThetaDDesign<Eigen::Dynamic, Eigen::Dynamic> d;
  d.Q = Eigen::MatrixXd::Identity(model.n, model.n);
  d.R = Eigen::MatrixXd::Identity(model.m, model.m);
  d.A0 = model.A0;
  d.g0 = model.B0;
  d.terms = K;
  d.k.assign(static_cast<std::size_t>(K), 0.0);
  d.a.assign(static_cast<std::size_t>(K), 0.0);
  return d;
}

constexpr int kStates = 16;  // distinct states visited in turn

template <class Controller>
void run(benchmark::State& state, Controller& c, int n) {
  std::mt19937_64 rng(99u + static_cast<unsigned>(n));
  std::normal_distribution<double> nd;
  std::vector<Eigen::VectorXd> xs;
  for (int i = 0; i < kStates; ++i) xs.push_back(Eigen::VectorXd::NullaryExpr(n, [&] { return 0.3 * nd(rng); }));
  Eigen::VectorXd u(c.model().inputs());
  int bad = 0;
  for (const auto& x : xs) bad += c.control(x, 1.0, u) != thetad::ControlStatus::Ok;  // warm-up
  std::size_t k = 0;
  thetad::bench::CycleSamples samples;
  const thetad::bench::AllocationScope allocs;
  for (auto _ : state) {
    const auto t0 = thetad::bench::CycleSamples::Clock::now();
    bad += c.control(xs[k], 1.0, u) != thetad::ControlStatus::Ok;
    benchmark::DoNotOptimize(u.data());
    benchmark::ClobberMemory();
    samples.add(state, t0, thetad::bench::CycleSamples::Clock::now());
    k = (k + 1 == xs.size()) ? 0 : k + 1;
  }
  allocs.finish(state);
  samples.finish(state);
  if (bad != 0) state.SkipWithError(("control status not Ok in " + std::to_string(bad) + " cycles").c_str());
}

void bm_theta_d(benchmark::State& state, int n, thetad::LyapunovMethod method) {
  const RandomSdcModel model = make_model(n);
  auto design = make_design(model, 2);
  design.lyapunov.method = method;
  thetad::ThetaDController<RandomSdcModel> c(model, design);
  run(state, c, n);
  if (method == thetad::LyapunovMethod::DenseInverse)
    thetad::bench::report_flops(state, thetad::bench::ThetaDFlopModel{n, model.m, 2, false}.cycle());
}

void bm_sdre_schur(benchmark::State& state, int n) {
  const RandomSdcModel model = make_model(n);
  thetad::reference::SdreController<RandomSdcModel> c(model, make_design(model, 2));
  run(state, c, n);
}

}  // namespace

int main(int argc, char** argv) {
  // As the tool does (verify/cli/main.cpp): one BLAS thread per call; the loaded library goes
  // into the JSON context, since per-cycle SDRE times depend on it (bench/report).
  thetad::limit_lapack_threads(1);
  benchmark::AddCustomContext("lapack", thetad::describe(thetad::loaded_lapack_backend()));
  benchmark::AddCustomContext("lapack_family", thetad::loaded_lapack_backend().family);
  // --sizes=4,8,16 (our own flag, removed before Google Benchmark parses the rest):
  // the CI smoke test uses small sizes; θ-D's offline synthesis at n = 64 (a 2080-square
  // Lyapunov operator, LU-inverted once) takes seconds.
  std::vector<int> sizes{4, 8, 16, 32, 64};
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a.rfind("--sizes=", 0) == 0) {
      sizes.clear();
      std::size_t pos = 8;
      while (pos < a.size()) {
        const std::size_t next = a.find(',', pos);
        sizes.push_back(std::stoi(a.substr(pos, next - pos)));
        pos = next == std::string::npos ? a.size() : next + 1;
      }
      for (int j = i; j + 1 < argc; ++j) argv[j] = argv[j + 1];
      --argc;
      --i;
    }
  }
  for (int n : sizes) {
    benchmark::RegisterBenchmark(("scaling/theta_d_k2/" + std::to_string(n)).c_str(), bm_theta_d, n,
                                 thetad::LyapunovMethod::DenseInverse)
        ->UseManualTime();
    benchmark::RegisterBenchmark(("scaling/theta_d_k2_schur/" + std::to_string(n)).c_str(), bm_theta_d, n,
                                 thetad::LyapunovMethod::Schur)
        ->UseManualTime();
    benchmark::RegisterBenchmark(("scaling/sdre_schur/" + std::to_string(n)).c_str(), bm_sdre_schur, n)->UseManualTime();
  }
  thetad::bench::register_peak_benchmarks();
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
