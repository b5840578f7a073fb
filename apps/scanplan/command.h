#pragma once

// The CLI's subcommands, registered in one place (commands.cc). Each command
// lives in its own file and provides a Register function that adds its
// CLI11 subcommand and returns the function that runs it.

#include <CLI/CLI.hpp>
#include <functional>
#include <string>
#include <vector>

#include "scanplan/util/status.h"

namespace scanplan::cli {

// Exit codes (STYLE.md): 0 ok, 1 bad input or planning failure, 2 usage, 3 internal.
inline constexpr int kExitOk = 0;
inline constexpr int kExitBadInput = 1;
inline constexpr int kExitUsage = 2;
inline constexpr int kExitInternal = 3;

// What a command's run function returns: OK, or the error the CLI prints as
// "scanplan <command>: error: <message>" with exit code 1 (3 for INTERNAL).
using RunFunction = std::function<Status()>;

struct Command {
  std::string name;
  CLI::App* app = nullptr;
  RunFunction run;
};

// Adds every subcommand to `app`. Defined in commands.cc, the one place that
// lists them.
std::vector<Command> RegisterCommands(CLI::App& app);

// One Register function per command file.
Command RegisterInfo(CLI::App& app);
Command RegisterRender(CLI::App& app);
Command RegisterFly(CLI::App& app);
Command RegisterSurvey(CLI::App& app);
Command RegisterScene(CLI::App& app);
Command RegisterRecon(CLI::App& app);
Command RegisterViews(CLI::App& app);
Command RegisterBench(CLI::App& app);
Command RegisterPlan(CLI::App& app);
Command RegisterScan(CLI::App& app);
Command RegisterEval(CLI::App& app);
Command RegisterExport(CLI::App& app);
Command RegisterView(CLI::App& app);
Command RegisterNext(CLI::App& app);

// `--colmap-threads N` of the commands that run COLMAP (recon, scan, next),
// bound to `threads`: one help text for all three.
CLI::Option* AddColmapThreadsOption(CLI::App* sub, int* threads);

}  // namespace scanplan::cli
