// `thetad report DIR`: writes DIR/report.md and DIR/plots/*.png (gnuplot) for a
// finished campaign directory (one holding summary.json).
#include <filesystem>
#include <fstream>
#include <iostream>

#include <nlohmann/json.hpp>

#include "command.hpp"
#include "thetad/verify/report.hpp"
#include "thetad/verify/simulation.hpp"

namespace {

struct ReportArgs {
  std::string dir;
  bool table = false;
};

nlohmann::json read_json_file(const std::filesystem::path& p) {
  std::ifstream in(p);
  if (!in) throw thetad::verify::InputError(p.string() + ": cannot open");
  try {
    return nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    throw thetad::verify::InputError(p.string() + ": malformed JSON: " + e.what());
  }
}

thetad::cli::Action setup_report(CLI::App& app) {
  auto args = std::make_shared<ReportArgs>();
  auto* sub = app.add_subcommand("report", "Write DIR/report.md with PNG plots (gnuplot) for a finished campaign");
  sub->add_option("DIR", args->dir, "campaign output directory (holds summary.json)")->required();
  sub->add_flag("--table", args->table, "only print the summary table (pass rates, worst errors, time per cycle)");
  return [args]() -> int {
    try {
      if (args->table) {
        const std::filesystem::path dir(args->dir);
        if (!std::filesystem::is_regular_file(dir / "summary.json")) {
          throw thetad::verify::InputError(args->dir + ": no summary.json -- not a finished campaign directory");
        }
        const auto summary = read_json_file(dir / "summary.json");
        const auto timing = std::filesystem::is_regular_file(dir / "timing.json") ? read_json_file(dir / "timing.json")
                                                                                 : nlohmann::json();
        std::cout << thetad::verify::format_summary_table(summary, timing);
        return thetad::cli::kExitOk;
      }
      const auto r = thetad::verify::write_report(args->dir);
      for (const auto& n : r.notes) std::cerr << "thetad report: note: " << n << '\n';
      std::cout << "report: " << r.report.string() << " (" << r.images.size() << " plots)\n";
      return thetad::cli::kExitOk;
    } catch (const thetad::verify::InputError& e) {
      std::cerr << "thetad report: error: " << e.what() << '\n';
      return thetad::cli::kExitBadInput;
    } catch (const std::exception& e) {
      std::cerr << "thetad report: error: " << e.what() << '\n';
      return thetad::cli::kExitFailure;
    }
  };
}

}  // namespace

THETAD_REGISTER_COMMAND("report", setup_report);
