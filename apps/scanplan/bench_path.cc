// scanplan bench path MAP.3dmap MAP.3dmap.3dscen [--limit N] [--json]: the
// flight module's path search on the Moving AI 3D benchmark (Brewer &
// Sturtevant, SoCS 2018). For each query: A* (must equal the published
// optimum) and Lazy Theta* (any angle, reported as its length over A*'s).
// Prints queries, mismatches (relative error > 1e-6), max_abs_error,
// mean_ms (A* per query, one thread), theta_ratio_mean and theta_mean_ms.

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "bench.h"
#include "scanplan/flight/movingai.h"
#include "scanplan/flight/path_search.h"
#include "scanplan/io/json_fields.h"
#include "scanplan/util/timer.h"

namespace scanplan::cli {
namespace {

struct BenchPathArgs {
  std::string map;
  std::string scenario;
  int64_t limit = 0;
  int64_t max_expansions = 20'000'000;
  bool json = false;
};

Status Run(const BenchPathArgs& args) {
  if (args.limit < 0) {
    return InvalidArgumentError(
        fmt::format("--limit = {} must be >= 0 (0 = every query)", args.limit));
  }
  if (args.max_expansions < 1) {
    return InvalidArgumentError(
        fmt::format("--max-expansions = {} must be >= 1", args.max_expansions));
  }
  const PathSearchOptions search{.max_expansions = args.max_expansions};
  ASSIGN_OR_RETURN(const VoxelGrid grid, ReadMovingAiMap(args.map));
  ASSIGN_OR_RETURN(const MovingAiScenario scenario, ReadMovingAiScenario(args.scenario));
  size_t count = scenario.queries.size();
  if (args.limit > 0) count = std::min(count, static_cast<size_t>(args.limit));
  PathSearcher searcher(grid);
  int64_t mismatches = 0;
  double max_abs_error = 0.0;
  double astar_seconds = 0.0;
  double theta_seconds = 0.0;
  double ratio_sum = 0.0;
  int64_t ratio_count = 0;
  int64_t expanded = 0;
  for (size_t q = 0; q < count; ++q) {
    const MovingAiQuery& query = scenario.queries[q];
    for (const Eigen::Vector3i& cell : {query.start, query.goal}) {
      if (!grid.IsFree(cell)) {
        return InvalidArgumentError(fmt::format(
            "{}:{}: voxel ({}, {}, {}) is outside the map or blocked in {}; is this the "
            "scenario of that map?",
            args.scenario, query.line, cell.x(), cell.y(), cell.z(), args.map));
      }
    }
    Timer timer;
    const GridPath astar = searcher.AStar(query.start, query.goal, search);
    astar_seconds += timer.ElapsedSeconds();
    expanded += astar.expanded;
    timer.Restart();
    const GridPath theta = searcher.LazyThetaStar(query.start, query.goal, search);
    theta_seconds += timer.ElapsedSeconds();
    for (const GridPath* path : {&astar, &theta}) {
      if (path->outcome == SearchOutcome::kExpansionLimit) {
        return FailedPreconditionError(fmt::format(
            "{}:{}: {} stopped after {} expanded cells without reaching the goal (raise "
            "--max-expansions = {})",
            args.scenario, query.line, path == &astar ? "A*" : "Lazy Theta*", path->expanded,
            args.max_expansions));
      }
    }
    const double error = astar.found() ? std::abs(astar.cost - query.optimal_cost) : INFINITY;
    max_abs_error = std::max(max_abs_error, error);
    if (!(error <= 1e-6 * std::max(1.0, query.optimal_cost))) ++mismatches;
    if (astar.found() && theta.found() && astar.cost > 0) {
      ratio_sum += theta.cost / astar.cost;
      ++ratio_count;
    }
  }
  const double n = std::max<double>(1.0, static_cast<double>(count));
  nlohmann::ordered_json out{
      {"map", scenario.map_name},
      {"queries", count},
      {"mismatches", mismatches},
      {"max_abs_error", max_abs_error},
      {"mean_ms", 1e3 * astar_seconds / n},
      {"theta_ratio_mean", ratio_count > 0 ? ratio_sum / ratio_count : 1.0},
      {"theta_mean_ms", 1e3 * theta_seconds / n},
      {"astar_expanded_mean", static_cast<double>(expanded) / n},
  };
  if (args.json) {
    std::fputs((JsonText(out, 2) + "\n").c_str(), stdout);
  } else {
    for (const auto& [key, value] : out.items()) {
      std::fputs(fmt::format("{}: {}\n", key, JsonText(value)).c_str(), stdout);
    }
  }
  return OkStatus();
}

}  // namespace

Command AddBenchPath(CLI::App& bench) {
  CLI::App* sub = bench.add_subcommand(
      "path",
      "A* and Lazy Theta* on Moving AI 3D queries: A* against the published optimal costs, "
      "Lazy Theta*'s length against A*'s");
  auto args = std::make_shared<BenchPathArgs>();
  sub->add_option("map", args->map, "Moving AI map (MAP.3dmap)")->required();
  sub->add_option("scenario", args->scenario, "Its queries (MAP.3dmap.3dscen)")->required();
  sub->add_option("--limit", args->limit, "Only the first N queries (0 = all)")
      ->capture_default_str();
  sub->add_option("--max-expansions", args->max_expansions,
                  "A query whose search expands more cells fails the run (a walled-in goal "
                  "on a large map would search every free cell)")
      ->capture_default_str();
  sub->add_flag("--json", args->json, "Print JSON");
  return {.name = "bench path", .app = sub, .run = [args] { return Run(*args); }};
}

}  // namespace scanplan::cli
