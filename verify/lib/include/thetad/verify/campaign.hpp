// The Monte Carlo campaign (issue 5): N dispersed runs of each scenario for each
// controller, in parallel with OpenMP, written run by run to an output directory,
// then summarized (summary.json, timing.json) and reported (report.md).
//
// Output layout of a campaign directory DIR (see verify/README.md):
//   DIR/campaign.json                               resolved configuration (written first)
//   DIR/runs/<scenario>/<pair>/<run>/metrics.json   every finished run (last file of a run);
//                                                   <pair> = the controller ("thetad") when one design
//                                                   is flown, "<controller>@<design label>" otherwise
//                                                   ("pid" always: PID flies no theta-D design)
//   DIR/runs/<scenario>/<controller>/<run>/trace.csv      1 Hz max |Euler error| per axis (every run)
//   DIR/runs/<scenario>/<controller>/<run>/history.csv    full history (runs < history_runs only)
//   DIR/summary.json, DIR/timing.json               only when every run finished
//   DIR/report.md, DIR/plots/*.png                  thetad report DIR
// Every file is written to a temporary sibling and renamed (atomic_file.hpp), so a
// killed or interrupted campaign leaves only complete files and no summary.json.
#pragma once

#include <atomic>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "thetad/verify/simulation.hpp"
#include "thetad/verify/summary.hpp"

namespace thetad::verify {

/// splitmix64 finalizer of (x + golden gamma): the output of Vigna's splitmix64
/// generator whose state is `x` (splitmix64(0) == 0xe220a8397b1dcdaf).
[[nodiscard]] constexpr std::uint64_t splitmix64(std::uint64_t x) noexcept {
  std::uint64_t z = x + 0x9e3779b97f4a7c15ULL;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

/// Per-run seed from (campaign seed, scenario ID, run index):
///   h = splitmix64(seed); for each byte b of the ID: h = splitmix64(h ^ b);
///   return splitmix64(h ^ run)
/// Independent of the controller (every controller flies the same dispersion
/// draw in run k: a paired comparison), of --jobs and of run order.
[[nodiscard]] std::uint64_t derive_seed(std::uint64_t seed, std::string_view scenario_id, int run) noexcept;

/// The text of the rule above, echoed in summary.json.
[[nodiscard]] std::string_view seed_derivation_text() noexcept;

/// A theta-D design file as a campaign or `thetad simulate` records it.
struct DesignInfo {
  std::filesystem::path file;  ///< the file (as resolved: relative to the campaign file, or as given)
  std::string label;           ///< short label: the file's stem ("rlv_ascent")
  std::string fingerprint;     ///< DesignFile::fingerprint, "fnv1a64:<16 hex>" over the file's bytes
  std::string attitude_error;  ///< the design's formulation, to_string(AttitudeError)
};

/// Loads and validates `file` (load_design_file: parse, synthesis) and describes it.
/// Throws InputError (file:line:column inside the design file; a missing file names it).
[[nodiscard]] DesignInfo describe_design(const std::filesystem::path& file);

/// {"path", "label", "fingerprint", "attitude_error"} (keys sorted), as summary.json,
/// timing.json and metrics.json record a design.
[[nodiscard]] nlohmann::json to_json(const DesignInfo& d);

/// Campaign settings: from a TOML file (load_campaign_config), then the command line.
struct CampaignConfig {
  std::filesystem::path catalog_dir;        ///< "" = default_catalog_dir()
  std::vector<std::string> scenarios{"all"};  ///< IDs, or {"all"}
  std::vector<std::string> controllers{"thetad", "sdre", "lqr", "pid"};
  int runs = 1;                  ///< Monte Carlo runs per scenario and controller, >= 1
  std::uint64_t seed = 1;        ///< campaign seed
  int jobs = 0;                  ///< worker threads; 0 = all cores (omp_get_num_procs)
  int history_runs = 1;          ///< runs 0..history_runs-1 keep history.csv (0 = none)
  /// Scenarios whose runs keep history.csv: {"all"}, {"paper"} (the paper's three
  /// cases, see paper_case_ids) or IDs (each must be flown by the campaign).
  std::vector<std::string> history_scenarios{"all"};
  double history_rate_hz = 10.0; ///< rate of history.csv and of the samples behind trace.csv
  bool compare_with_sdre = true; ///< theta-D runs with history also fly an SDRE shadow
  /// theta-D design files flown side by side; empty = {default_design_file()}. theta-D,
  /// LQR and SDRE (and the SDRE shadow) fly once per design, PID once (it uses none).
  std::vector<std::filesystem::path> designs;
  /// Throws InputError naming the setting and the violated condition.
  void validate() const;
};

/// Reads a campaign TOML file: a [campaign] table with the keys of CampaignConfig
/// (scenarios = "all" or a list of IDs, controllers, runs, seed, jobs,
/// history_runs, history_scenarios ("all", "paper" or a list of IDs),
/// history_rate_hz, compare_with_sdre, catalog_dir relative to the file, designs = a list of
/// design files relative to the campaign file). Unknown keys, wrong types and a design file
/// that does not exist throw InputError with file:line:column (of the key's element).
[[nodiscard]] CampaignConfig load_campaign_config(const std::filesystem::path& file);

/// One controller x design pair of a campaign (a column of its tables).
struct CampaignPair {
  ControllerKind controller = ControllerKind::ThetaD;
  int design = -1;   ///< index into CampaignPlan::designs; -1 for PID (design-independent)
  std::string key;   ///< "thetad" with one design, else "thetad@<label>"; "pid" always
};

/// A resolved campaign: the scenarios and controller x design pairs it flies.
struct CampaignPlan {
  CampaignConfig config;
  std::vector<Scenario> scenarios;          ///< in catalog order of the requested IDs
  std::vector<ControllerKind> controllers;  ///< in the requested order
  std::vector<DesignInfo> designs;          ///< in the requested order (at least one)
  /// Controller-major: for each controller, one pair per design (PID: one pair).
  std::vector<CampaignPair> pairs;
  std::vector<char> keep_history;           ///< per scenario: its runs < history_runs keep history.csv
  std::string catalog_fingerprint;          ///< fnv1a64 over the catalog's file names + bytes
  [[nodiscard]] std::size_t total_runs() const noexcept;
};

/// Loads the catalog and the design files, resolves IDs and controller names. Throws
/// InputError for an unknown scenario ID or controller, a duplicate, a bad catalog, a
/// bad design file, or two designs with the same label (file stem).
[[nodiscard]] CampaignPlan plan_campaign(const CampaignConfig& config);

/// Outcome of run_campaign.
struct CampaignOutcome {
  bool complete = false;     ///< every run finished (summary written)
  std::size_t finished = 0;  ///< runs finished (and written)
  std::size_t total = 0;
  std::size_t passed = 0;
  double wall_seconds = 0.0;
  nlohmann::json summary;    ///< summary.json content (when complete)
  nlohmann::json timing;     ///< timing.json content (when complete)
};

struct CampaignHooks {
  /// Checked before each run; when it becomes true workers take no new runs and
  /// run_campaign returns with complete == false (no summary written).
  const std::atomic<bool>* stop = nullptr;
  bool progress_bar = false;  ///< draw a progress bar on stderr
};

/// Runs the plan into `out_dir` (which must exist and be writable), writing each
/// run as it finishes and, when all finished, summary.json and timing.json.
/// Throws std::runtime_error on an I/O failure or a failed run (first by run order).
/// With glibc it raises malloc's trim threshold (M_TRIM_THRESHOLD, 256 MiB) for the
/// process: every run allocates and frees a few hundred kB (controller clone, history),
/// which glibc otherwise returns to the kernel and faults back in on the next run
/// (measured: ~100 page faults per run, ~4% of a 46 x 25 campaign's wall time).
[[nodiscard]] CampaignOutcome run_campaign(const CampaignPlan& plan, const std::filesystem::path& out_dir,
                                           const CampaignHooks& hooks = {});

/// The directory of one run: runs/<scenario>/<pair key>/<run as 4 digits>.
[[nodiscard]] std::filesystem::path run_directory(std::string_view scenario_id, std::string_view pair_key, int run);

/// The paper's three cases among `scenarios` (first match each; steady reference
/// winds allowed, no dispersions): ("nominal", id) -- a nominal-family scenario
/// without events; ("elevon_lock", id) -- the right inboard elevon locked at 10 deg
/// from 50 s for 30 s, nothing else; ("power_pack_out", id) -- power-pack-out at
/// 105 s, nothing else. Roles not found are left out.
[[nodiscard]] std::vector<std::pair<std::string, std::string>> paper_case_ids(const std::vector<Scenario>& scenarios);

/// 1 Hz bins of max |Euler error| per axis from a history (columns with names
/// containing "err" and "roll"/"pitch"/"yaw", or computed as commanded - sensed).
/// CSV: "t_s,roll_err_deg,pitch_err_deg,yaw_err_deg"; empty string if the
/// history lacks the columns.
[[nodiscard]] std::string error_trace_csv(const History& history);

}  // namespace thetad::verify
