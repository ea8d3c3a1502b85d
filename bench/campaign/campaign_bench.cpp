// Campaign throughput (issue 5, item 5).
//
// Campaign/<scenarios>/<runs>: the theta-D-only campaign exactly as `thetad
// campaign --controllers thetad --runs <runs> --history-runs 0` runs it
// (run_campaign: OpenMP over all cores, every run's metrics.json and trace.csv
// written to a temporary directory, summary built), measured end to end, one
// iteration. Goal: Campaign/46/100 <= 60 s wall on a 2-core machine; counters
// `wall_s`, `goal_met` (1/0, -1 for the other sizes) and `wall_over_goal` (wall_s /
// 60 s: < 1 met, 1.2 = 20% over). `sim_s_per_wall_s` is simulated flight time per
// wall second for the whole machine, `ms_per_run` the wall time of one run
// (mean over runs, each on one thread). `load_avg` is the 1-minute load average
// when the campaign started: a loaded machine inflates every wall figure.
//
// SimulatedSecondsPerWallSecond/<controller>: one thread flying the nominal case
// (S01, dispersed seeds) with each controller; counter `sim_s_per_wall_s` per
// thread, and `campaign_46x100_est_s`: the extrapolated wall time of a 46 x 100
// campaign of that controller on omp_get_num_procs() cores, assuming perfect
// scaling and the nominal case's duration (an estimate, stated as such).
#include <benchmark/benchmark.h>
#include <omp.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "thetad/verify/campaign.hpp"
#include "thetad/verify/simulation.hpp"

namespace fs = std::filesystem;
namespace tv = thetad::verify;

namespace {

void Campaign(benchmark::State& state) {
  const int nscen = static_cast<int>(state.range(0));
  const int runs = static_cast<int>(state.range(1));
  tv::CampaignConfig cfg;
  cfg.controllers = {"thetad"};
  cfg.runs = runs;
  cfg.seed = 20040101;
  cfg.history_runs = 0;
  cfg.compare_with_sdre = false;
  tv::CampaignPlan plan = tv::plan_campaign(cfg);
  if (static_cast<int>(plan.scenarios.size()) > nscen) plan.scenarios.resize(static_cast<std::size_t>(nscen));
  const fs::path out = fs::temp_directory_path() / ("thetad_bench_campaign_" + std::to_string(::getpid()));
  double wall = 0.0, sim = 0.0, run_wall = 0.0;
  double load[1] = {-1.0};
  std::size_t passed = 0;
  for (auto _ : state) {
    if (getloadavg(load, 1) != 1) load[0] = -1.0;
    fs::remove_all(out);
    fs::create_directories(out);
    const auto t0 = std::chrono::steady_clock::now();
    const tv::CampaignOutcome r = tv::run_campaign(plan, out);
    wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    passed = r.passed;
    sim = r.timing["controllers"]["thetad"]["simulated_seconds"].get<double>();
    run_wall = r.timing["controllers"]["thetad"]["run_wall_seconds"].get<double>();
    benchmark::DoNotOptimize(passed);
  }
  fs::remove_all(out);
  state.counters["runs"] = static_cast<double>(plan.total_runs());
  state.counters["passed"] = static_cast<double>(passed);
  state.counters["wall_s"] = wall;
  state.counters["threads"] = omp_get_num_procs();
  state.counters["sim_s_per_wall_s"] = sim / wall;
  state.counters["ms_per_run"] = 1e3 * run_wall / static_cast<double>(plan.total_runs());
  state.counters["load_avg"] = load[0];
  const bool goal_size = nscen == 46 && runs == 100;
  state.counters["goal_met"] = goal_size ? (wall <= 60.0 ? 1.0 : 0.0) : -1.0;
  state.counters["wall_over_goal"] = goal_size ? wall / 60.0 : -1.0;
}
BENCHMARK(Campaign)->Args({46, 100})->Args({46, 4})->Iterations(1)->Unit(benchmark::kSecond)->UseRealTime();

void SimulatedSecondsPerWallSecond(benchmark::State& state, tv::ControllerKind kind) {
  const std::vector<tv::Scenario> catalog = tv::load_catalog();
  const tv::Scenario& nominal = tv::find_scenario(catalog, "S01");
  tv::RunOptions opt;
  opt.controller = kind;
  opt.record_history = false;
  double sim = 0.0, wall = 0.0;
  int run = 0;
  for (auto _ : state) {
    opt.seed = tv::derive_seed(1, nominal.id, run++);
    const auto t0 = std::chrono::steady_clock::now();
    const tv::RunResult r = tv::run_scenario(nominal, opt);
    wall += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    sim += r.metrics.cutoff_time_s;
    benchmark::DoNotOptimize(r.passed);
  }
  state.counters["sim_s_per_wall_s"] = benchmark::Counter(sim, benchmark::Counter::kIsRate);
  state.counters["sim_s_per_run"] = sim / static_cast<double>(run);
  // Extrapolation (not a measurement): 4600 runs spread over all cores.
  state.counters["campaign_46x100_est_s"] = 4600.0 / omp_get_num_procs() * wall / static_cast<double>(run);
}
BENCHMARK_CAPTURE(SimulatedSecondsPerWallSecond, thetad, tv::ControllerKind::ThetaD)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(SimulatedSecondsPerWallSecond, sdre, tv::ControllerKind::Sdre)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(SimulatedSecondsPerWallSecond, lqr, tv::ControllerKind::Lqr)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(SimulatedSecondsPerWallSecond, pid, tv::ControllerKind::Pid)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
