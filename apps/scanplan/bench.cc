// scanplan bench tsp|path ...: solvers measured against external optima.

#include "bench.h"

#include <vector>

namespace scanplan::cli {

Command RegisterBench(CLI::App& app) {
  CLI::App* bench = app.add_subcommand(
      "bench", "Measure the solvers against external optima (TSPLIB, Moving AI 3D)");
  bench->require_subcommand(1);
  auto subcommands = std::make_shared<std::vector<Command>>();
  subcommands->push_back(AddBenchTsp(*bench));
  subcommands->push_back(AddBenchPath(*bench));
  return {.name = "bench", .app = bench, .run = [subcommands]() -> Status {
            for (const Command& sub : *subcommands) {
              if (sub.app->parsed()) return sub.run();
            }
            return InvalidArgumentError("bench: no subcommand given; see scanplan bench --help");
          }};
}

}  // namespace scanplan::cli
