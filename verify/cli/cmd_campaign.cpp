// `thetad campaign`: the Monte Carlo campaign (issue 5). See campaign.hpp for the
// output layout and verify/README.md for summary.json.
//
// Exit codes: 0 finished (whatever the pass rate; see summary.json), 2 bad input
// (nothing written), 130 interrupted by SIGINT/SIGTERM (finished runs kept, no
// summary.json), 1 the report failed, 3 internal error.
#include <unistd.h>

#include <atomic>
#include <csignal>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <optional>
#include <sstream>

#include <fmt/format.h>

#include "command.hpp"
#include "thetad/verify/campaign.hpp"
#include "thetad/verify/design_file.hpp"
#include "thetad/verify/progress.hpp"
#include "thetad/verify/report.hpp"
#include "thetad/verify/simulation.hpp"

namespace {
namespace fs = std::filesystem;
namespace tv = thetad::verify;

constexpr int kExitInterrupted = 130;

std::atomic<bool> g_stop{false};
static_assert(std::atomic<bool>::is_always_lock_free, "the signal handler needs a lock-free flag");

extern "C" void on_signal(int sig) {
  g_stop.store(true);
  // A second Ctrl-C kills at once.
  std::signal(sig, SIG_DFL);
  const char msg[] = "\nthetad campaign: interrupt: finishing the runs in progress (Ctrl-C again to kill)\n";
  [[maybe_unused]] const auto n = ::write(STDERR_FILENO, msg, sizeof msg - 1);
}

struct CampaignArgs {
  std::string config;
  std::string scenarios;
  std::string controllers;
  std::optional<long long> runs;
  std::optional<unsigned long long> seed;
  std::optional<int> jobs;
  std::optional<int> history_runs;
  std::string history_scenarios;
  std::string catalog;
  std::vector<std::string> designs;
  std::string out;
  bool no_report = false;
  bool force = false;
  bool quiet = false;
};

std::vector<std::string> split_list(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ',')) {
    const auto b = item.find_first_not_of(" \t"), e = item.find_last_not_of(" \t");
    if (b == std::string::npos) throw tv::InputError(fmt::format("empty element in list '{}'", s));
    out.push_back(item.substr(b, e - b + 1));
  }
  if (out.empty()) throw tv::InputError("empty list");
  return out;
}

bool is_campaign_dir(const fs::path& dir) {
  return fs::exists(dir / "campaign.json") || fs::exists(dir / "summary.json");
}

// Checks that `out` can become the campaign directory without writing anything.
void check_out_dir(const fs::path& out, bool force) {
  std::error_code ec;
  if (fs::exists(out, ec)) {
    if (!fs::is_directory(out, ec)) throw tv::InputError(fmt::format("--out {}: exists and is not a directory", out.string()));
    if (::access(out.c_str(), W_OK | X_OK) != 0) {
      throw tv::InputError(fmt::format("--out {}: not writable ({})", out.string(), std::strerror(errno)));
    }
    if (!fs::is_empty(out, ec)) {
      if (!force) throw tv::InputError(fmt::format("--out {}: not empty (use --force to replace a previous campaign)", out.string()));
      if (!is_campaign_dir(out)) {
        throw tv::InputError(fmt::format("--out {}: not empty and not a campaign directory; refusing to replace it", out.string()));
      }
    }
    return;
  }
  // The nearest existing ancestor must be a writable directory.
  fs::path p = fs::absolute(out, ec).parent_path();
  while (!p.empty() && !fs::exists(p, ec)) p = p.parent_path();
  if (p.empty() || !fs::is_directory(p, ec)) {
    throw tv::InputError(fmt::format("--out {}: cannot be created ({} is not a directory)", out.string(), p.string()));
  }
  if (::access(p.c_str(), W_OK | X_OK) != 0) {
    throw tv::InputError(fmt::format("--out {}: cannot be created ({} is not writable)", out.string(), p.string()));
  }
}

void clear_campaign_dir(const fs::path& out) {
  for (const char* name : {"summary.json", "timing.json", "report.md", "campaign.json"}) fs::remove(out / name);
  for (const char* name : {"runs", "plots"}) fs::remove_all(out / name);
}

thetad::cli::Action setup_campaign(CLI::App& app) {
  auto a = std::make_shared<CampaignArgs>();
  auto* sub = app.add_subcommand("campaign", "Monte Carlo campaign: N dispersed runs of each scenario per controller");
  sub->add_option("--config", a->config,
                  "campaign TOML file (default: " THETAD_DATA_DIR "/campaigns/default.toml)");
  sub->add_option("--scenarios", a->scenarios, "comma-separated scenario IDs, or 'all'");
  sub->add_option("--controllers", a->controllers, "comma-separated: thetad,sdre,lqr,pid");
  sub->add_option("--runs", a->runs, "Monte Carlo runs per scenario and controller (>= 1)");
  sub->add_option("--seed", a->seed, "campaign seed (per-run seeds derive from it)");
  sub->add_option("--jobs,-j", a->jobs, "worker threads (default: all cores)");
  sub->add_option("--history-runs", a->history_runs, "runs 0..K-1 keep history.csv (default 1)");
  sub->add_option("--history-scenarios", a->history_scenarios,
                  "scenarios keeping history.csv: comma-separated IDs, 'all' or 'paper' (the paper's three cases)");
  sub->add_option("--catalog", a->catalog, "scenario catalog directory (default: data/scenarios)");
  sub->add_option("--design", a->designs,
                  "theta-D design file; repeat to fly several side by side (replaces the config's `designs`; "
                  "default: " + tv::default_design_file().string() + ")")
      ->expected(1)
      ->take_all();
  sub->add_option("--out", a->out, "output directory (created; must be empty unless --force)")->required();
  sub->add_flag("--no-report", a->no_report, "do not run `thetad report` at the end");
  sub->add_flag("--force", a->force, "replace a previous campaign in --out");
  sub->add_flag("--quiet,-q", a->quiet, "no progress bar and no summary table");

  return [a]() -> int {
    tv::CampaignPlan plan;
    const fs::path out(a->out);
    try {
      const fs::path cfg_file = a->config.empty() ? fs::path(THETAD_DATA_DIR) / "campaigns" / "default.toml" : fs::path(a->config);
      tv::CampaignConfig cfg = tv::load_campaign_config(cfg_file);
      if (!a->scenarios.empty()) cfg.scenarios = a->scenarios == "all" ? std::vector<std::string>{"all"} : split_list(a->scenarios);
      if (!a->controllers.empty()) cfg.controllers = split_list(a->controllers);
      if (a->runs) {
        if (*a->runs < 1 || *a->runs > 1000000) throw tv::InputError(fmt::format("--runs: must be in [1, 1000000], got {}", *a->runs));
        cfg.runs = static_cast<int>(*a->runs);
      }
      if (a->seed) cfg.seed = *a->seed;
      if (a->jobs) cfg.jobs = *a->jobs;
      if (a->history_runs) cfg.history_runs = *a->history_runs;
      if (!a->history_scenarios.empty()) {
        cfg.history_scenarios = (a->history_scenarios == "all" || a->history_scenarios == "paper")
                                    ? std::vector<std::string>{a->history_scenarios}
                                    : split_list(a->history_scenarios);
      }
      if (!a->catalog.empty()) cfg.catalog_dir = a->catalog;
      if (!a->designs.empty()) {
        cfg.designs.clear();
        for (const auto& d : a->designs) {
          if (d.empty()) throw tv::InputError("--design: empty file name");
          cfg.designs.emplace_back(d);
        }
      }
      plan = tv::plan_campaign(cfg);
      check_out_dir(out, a->force);
    } catch (const tv::InputError& e) {
      std::cerr << "thetad campaign: error: " << e.what() << '\n';
      return thetad::cli::kExitBadInput;
    }

    try {
      std::error_code ec;
      if (fs::exists(out) && !fs::is_empty(out)) clear_campaign_dir(out);
      fs::create_directories(out, ec);
      if (ec) {
        std::cerr << "thetad campaign: error: --out " << out.string() << ": " << ec.message() << '\n';
        return thetad::cli::kExitBadInput;
      }
    } catch (const std::exception& e) {
      std::cerr << "thetad campaign: error: --out " << out.string() << ": " << e.what() << '\n';
      return thetad::cli::kExitBadInput;
    }

    std::signal(SIGINT, on_signal);
    std::signal(SIGTERM, on_signal);
    const bool bar = !a->quiet && tv::ProgressBar::stderr_is_terminal();
    if (!a->quiet) {
      std::cerr << fmt::format("thetad campaign: {} scenarios x {} controller x design pairs x {} runs = {} runs -> {}\n",
                               plan.scenarios.size(), plan.pairs.size(), plan.config.runs, plan.total_runs(),
                               out.string());
      for (const auto& d : plan.designs) {
        std::cerr << fmt::format("thetad campaign: design {} ({}, {}): {}\n", d.label, d.attitude_error, d.fingerprint,
                                 d.file.string());
      }
    }
    tv::CampaignOutcome r;
    try {
      r = tv::run_campaign(plan, out, tv::CampaignHooks{&g_stop, bar});
    } catch (const tv::InputError& e) {
      std::cerr << "thetad campaign: error: " << e.what() << '\n';
      return thetad::cli::kExitBadInput;
    }
    std::signal(SIGINT, SIG_DFL);
    std::signal(SIGTERM, SIG_DFL);
    if (!r.complete) {
      std::cerr << fmt::format(
          "thetad campaign: interrupted: {} of {} runs finished and kept in {}; no summary.json written\n", r.finished,
          r.total, (out / "runs").string());
      return kExitInterrupted;
    }
    if (!a->quiet) {
      std::cout << fmt::format("campaign: {} runs in {:.1f} s, {} passed ({:.1f}%)\n\n", r.total, r.wall_seconds,
                               r.passed, 100.0 * static_cast<double>(r.passed) / static_cast<double>(r.total));
      std::cout << tv::format_summary_table(r.summary, r.timing) << '\n';
      std::cout << "summary: " << (out / "summary.json").string() << '\n';
    }
    if (a->no_report) return thetad::cli::kExitOk;
    try {
      const auto rep = tv::write_report(out);
      for (const auto& n : rep.notes) std::cerr << "thetad campaign: report note: " << n << '\n';
      std::cout << "report: " << rep.report.string() << " (" << rep.images.size() << " plots)\n";
    } catch (const std::exception& e) {
      std::cerr << "thetad campaign: report failed: " << e.what() << '\n';
      return thetad::cli::kExitFailure;
    }
    return thetad::cli::kExitOk;
  };
}

}  // namespace

THETAD_REGISTER_COMMAND("campaign", setup_campaign);
