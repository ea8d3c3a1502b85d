// `thetad` -- the command-line tool of the verification suite.
//
// Subcommands register themselves (command.hpp). Errors in the command line or
// in input files exit with code 2 and a message on stderr; nothing is written.
#include "command.hpp"

#include "thetad/lapack_backend.hpp"

#include <algorithm>
#include <exception>
#include <functional>
#include <iostream>

namespace thetad::cli {
std::vector<Command>& registry() {
  static std::vector<Command> commands;
  return commands;
}
}  // namespace thetad::cli

int main(int argc, char** argv) {
  using namespace thetad::cli;
  CLI::App app{"thetad -- theta-D suboptimal nonlinear control: design, simulation, campaigns"};
  app.require_subcommand(1);
  // Every matrix this tool factors is small (n <= 18): a threaded BLAS only competes with the
  // campaign's workers (thetad/lapack_backend.hpp). Pinned before anything calls LAPACK.
  thetad::limit_lapack_threads(1);
  app.set_version_flag("--version", std::function<std::string()>([] {
    return std::string("thetad ") + THETAD_VERSION + "\nBLAS/LAPACK: " + thetad::describe(thetad::loaded_lapack_backend());
  }));

  auto& commands = registry();
  std::sort(commands.begin(), commands.end(), [](const Command& a, const Command& b) { return a.name < b.name; });
  std::vector<std::pair<CLI::App*, Action>> actions;
  for (const auto& cmd : commands) {
    const auto before = app.get_subcommands({}).size();
    Action action = cmd.setup(app);
    auto subs = app.get_subcommands({});
    if (subs.size() > before) actions.emplace_back(subs.back(), std::move(action));
  }

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return kExitBadInput;
  }

  try {
    for (auto& [sub, action] : actions) {
      if (sub->parsed()) return action();
    }
  } catch (const std::exception& e) {
    std::cerr << "thetad: internal error: " << e.what() << '\n';
    return kExitInternal;
  }
  std::cerr << "thetad: no subcommand\n";
  return kExitBadInput;
}
