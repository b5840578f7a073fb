// scanplan: automatic 3D scanning with a drone and photogrammetry.
//
// The dispatcher: parses the command line, runs the chosen subcommand, turns
// its Status into an exit code, and catches every exception as a last
// barrier (STYLE.md).

#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>
#include <string>

#include "command.h"
#include "scanplan/util/interrupt.h"
#include "scanplan/util/log.h"
#include "scanplan/util/status.h"

namespace scanplan::cli {
namespace {

int Main(int argc, char** argv) {
  InstallInterruptHandlers();  // Ctrl-C ends COLMAP children and removes temporaries
  CLI::App app{
      "scanplan: plan drone flights that scan a whole 3D object or scene with "
      "photogrammetry",
      "scanplan"};
  app.set_version_flag("--version", std::string("scanplan ") + SCANPLAN_VERSION);
  app.require_subcommand(1);
  bool verbose = false;
  app.add_flag("-v,--verbose", verbose, "Log debug messages to stderr");
  std::vector<Command> commands = RegisterCommands(app);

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
    return kExitUsage;
  }
  if (verbose) SetMinLogLevel(LogLevel::kDebug);

  for (const Command& command : commands) {
    if (!command.app->parsed()) continue;
    const Status status = command.run();
    if (status.ok()) return kExitOk;
    std::fprintf(stderr, "scanplan %s: error: %s\n", command.name.c_str(),
                 status.message().c_str());
    return status.code() == StatusCode::kInternal ? kExitInternal : kExitBadInput;
  }
  std::fprintf(stderr, "scanplan: no command given; see scanplan --help\n");
  return kExitUsage;
}

}  // namespace
}  // namespace scanplan::cli

int main(int argc, char** argv) {
  try {
    return scanplan::cli::Main(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "scanplan: internal error: %s\n", e.what());
  } catch (...) {
    std::fprintf(stderr, "scanplan: internal error: unknown exception\n");
  }
  return scanplan::cli::kExitInternal;
}
