// Subcommand registry of the `thetad` tool.
//
// Each cmd_<name>.cpp defines a setup function that adds its subcommand to the
// CLI11 app and registers it with THETAD_REGISTER_COMMAND. The callback runs
// after parsing and returns the process exit code. Exit codes are shared by all
// subcommands (see ExitCode).
#pragma once

#include <CLI/CLI.hpp>

#include <functional>
#include <string>
#include <vector>

namespace thetad::cli {

/// Process exit codes of every subcommand.
enum ExitCode : int {
  kExitOk = 0,        ///< success
  kExitFailure = 1,   ///< the run worked but a check failed (e.g. a scenario's criteria)
  kExitBadInput = 2,  ///< bad command line or input file; nothing was written
  kExitInternal = 3,  ///< unexpected internal error
};

/// The action of a parsed subcommand; returns an ExitCode.
using Action = std::function<int()>;

/// Adds a subcommand to `app` and returns the action to run if it was chosen.
using Setup = Action (*)(CLI::App& app);

struct Command {
  std::string name;
  Setup setup;
};

/// All registered subcommands (static registration from each cmd_*.cpp).
std::vector<Command>& registry();

inline bool register_command(std::string name, Setup setup) {
  registry().push_back(Command{std::move(name), setup});
  return true;
}

}  // namespace thetad::cli

#define THETAD_CONCAT_INNER(a, b) a##b
#define THETAD_CONCAT(a, b) THETAD_CONCAT_INNER(a, b)
#define THETAD_REGISTER_COMMAND(name, setup) \
  static const bool THETAD_CONCAT(thetad_command_registered_, __LINE__) = ::thetad::cli::register_command(name, setup)
