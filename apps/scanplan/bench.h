#pragma once

// The subcommands of `scanplan bench` (bench.cc): each measures one solver
// against external optima and prints its figures as JSON on stdout. One file
// per subcommand, each providing an Add function that adds its CLI11
// subcommand under `bench` and returns its run function.

#include <CLI/CLI.hpp>

#include "command.h"

namespace scanplan::cli {

// `scanplan bench tsp FILE.tsp`: the tour solver on a TSPLIB instance (bench_tsp.cc).
Command AddBenchTsp(CLI::App& bench);
// `scanplan bench path MAP.3dmap MAP.3dmap.3dscen`: path search on Moving AI
// 3D queries (bench_path.cc).
Command AddBenchPath(CLI::App& bench);

}  // namespace scanplan::cli
