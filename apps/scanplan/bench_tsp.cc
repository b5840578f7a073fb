// scanplan bench tsp FILE.tsp | --grid WxH | --circle N [--method local|christofides|mst]
//     [--time-limit-s S] [--max-rounds R] [--seed N] [--open] [--optimal L] [--json]
//
// Solves one instance with the tour solver (scanplan/tour/tsp.h) and prints
// its name, size, tour length and solve time; with a known optimum also the
// gap. The optimum comes from --optimal, or from optimal_values.txt in the
// .tsp file's folder (shared/data/tsplib lists its 8 instances), or, for the
// constructed instances, from geometry:
//   --grid WxH   W x H points of unit spacing; the optimal closed tour is
//                W*H when W*H is even, W*H - 1 + sqrt(2) when odd (W, H >= 2);
//                the optimal open path from a corner is W*H - 1
//   --circle N   N points evenly on a circle of radius 100; the optimal tour
//                is the polygon, N * 200 sin(pi / N); the open path one chord
//                less
// "seconds" is the solver's wall-clock time (reading the file excluded).

#include <fmt/format.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "bench.h"
#include "scanplan/tour/tsp.h"
#include "scanplan/tour/tsplib.h"

namespace scanplan::cli {
namespace {

namespace fs = std::filesystem;

struct BenchTspArgs {
  std::string file;
  std::string grid;
  int circle = 0;
  std::string method = "local";
  double time_limit_s = TourOptions{}.time_limit_s;
  int64_t max_rounds = TourOptions{}.max_rounds;
  uint64_t seed = TourOptions{}.seed;
  bool open = false;
  std::optional<double> optimal;
  bool json = false;
};

struct Instance {
  std::string name;
  CostMatrix costs;
  std::optional<double> optimal_closed;
  std::optional<double> optimal_open;
};

CostMatrix EuclideanCosts(const std::vector<Eigen::Vector2d>& points) {
  const int n = static_cast<int>(points.size());
  CostMatrix costs(n, n);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) costs(i, j) = (points[i] - points[j]).norm();
  }
  return costs;
}

StatusOr<Instance> GridInstance(const std::string& text) {
  int width = 0;
  int height = 0;
  char x = 0;
  char rest = 0;
  if (std::sscanf(text.c_str(), "%d%c%d%c", &width, &x, &height, &rest) != 3 ||
      (x != 'x' && x != 'X') || width < 2 || height < 2 ||
      width * static_cast<long>(height) > 20000) {
    return InvalidArgumentError(
        fmt::format("--grid: '{}' is not WxH with W, H >= 2 and W*H <= 20000 (e.g. 40x25)", text));
  }
  std::vector<Eigen::Vector2d> points;
  for (int row = 0; row < height; ++row) {
    for (int column = 0; column < width; ++column) points.emplace_back(column, row);
  }
  const int n = width * height;
  return Instance{.name = fmt::format("grid{}x{}", width, height),
                  .costs = EuclideanCosts(points),
                  .optimal_closed = n % 2 == 0 ? n : n - 1 + std::sqrt(2.0),
                  .optimal_open = n - 1.0};
}

StatusOr<Instance> CircleInstance(int n) {
  if (n < 3 || n > 20000) {
    return InvalidArgumentError(fmt::format("--circle: {} points; expected 3..20000", n));
  }
  std::vector<Eigen::Vector2d> points;
  for (int i = 0; i < n; ++i) {
    const double angle = 2.0 * M_PI * i / n;
    points.emplace_back(100.0 * std::cos(angle), 100.0 * std::sin(angle));
  }
  const double chord = 200.0 * std::sin(M_PI / n);
  return Instance{.name = fmt::format("circle{}", n),
                  .costs = EuclideanCosts(points),
                  .optimal_closed = n * chord,
                  .optimal_open = (n - 1) * chord};
}

StatusOr<Instance> FileInstance(const std::string& file) {
  ASSIGN_OR_RETURN(TsplibInstance tsplib, ReadTsplib(file));
  Instance instance{.name = tsplib.name.empty() ? fs::path(file).stem().string() : tsplib.name,
                    .costs = std::move(tsplib.costs)};
  const fs::path values = fs::path(file).parent_path() / "optimal_values.txt";
  if (fs::exists(values)) {
    ASSIGN_OR_RETURN(const auto optima, ReadTsplibOptimalValues(values));
    const auto it = optima.find(instance.name);
    if (it != optima.end()) instance.optimal_closed = it->second;
  }
  return instance;
}

Status Run(const BenchTspArgs& args) {
  const int sources = !args.file.empty() + !args.grid.empty() + (args.circle != 0);
  if (sources != 1) {
    return InvalidArgumentError(
        "bench tsp: give exactly one instance: FILE.tsp, --grid WxH or --circle N");
  }
  ASSIGN_OR_RETURN(const TourMethod method, ParseTourMethod(args.method));
  const TourOptions options{.method = method,
                            .closed = !args.open,
                            .time_limit_s = args.time_limit_s,
                            .max_rounds = args.max_rounds,
                            .seed = args.seed};
  RETURN_IF_ERROR(options.Check());
  Instance instance;
  if (!args.file.empty()) {
    ASSIGN_OR_RETURN(instance, FileInstance(args.file));
  } else if (!args.grid.empty()) {
    ASSIGN_OR_RETURN(instance, GridInstance(args.grid));
  } else {
    ASSIGN_OR_RETURN(instance, CircleInstance(args.circle));
  }
  std::optional<double> optimal = args.open ? instance.optimal_open : instance.optimal_closed;
  if (args.optimal) optimal = *args.optimal;
  ASSIGN_OR_RETURN(const TourResult result, SolveTour(instance.costs, options));

  nlohmann::ordered_json out;
  out["name"] = instance.name;
  out["n"] = instance.costs.rows();
  out["method"] = args.method;
  out["closed"] = options.closed;
  out["length"] = result.length;
  out["seconds"] = result.seconds;
  out["rounds"] = result.rounds;
  if (optimal) {
    out["optimal"] = *optimal;
    out["gap_percent"] = *optimal > 0 ? 100.0 * (result.length / *optimal - 1.0) : 0.0;
  }
  if (args.json) {
    fmt::print("{}\n", out.dump(2));
  } else {
    for (const auto& [key, value] : out.items()) fmt::print("{}: {}\n", key, value.dump());
  }
  return OkStatus();
}

}  // namespace

Command AddBenchTsp(CLI::App& bench) {
  auto args = std::make_shared<BenchTspArgs>();
  CLI::App* sub = bench.add_subcommand(
      "tsp", "The tour solver on a TSPLIB instance or a constructed one (grid, circle)");
  sub->add_option("file", args->file, "TSPLIB .tsp file (TYPE TSP)");
  sub->add_option("--grid", args->grid, "Instead of a file: a WxH grid of unit spacing");
  sub->add_option("--circle", args->circle, "Instead of a file: N points on a circle");
  sub->add_option("--method", args->method, "local, christofides or mst")
      ->check(CLI::IsMember({"local", "christofides", "mst"}))
      ->capture_default_str();
  sub->add_option("--time-limit-s", args->time_limit_s,
                  "Local search time limit, seconds (0 = none)")
      ->capture_default_str();
  sub->add_option("--max-rounds", args->max_rounds, "Local search kicks (0 = unlimited)")
      ->capture_default_str();
  sub->add_option("--seed", args->seed, "Seed of the local search's kicks")->capture_default_str();
  sub->add_flag("--open", args->open, "An open path from node 1 instead of a closed tour");
  sub->add_option("--optimal", args->optimal, "Known optimal length, for the gap");
  sub->add_flag("--json", args->json, "Print JSON");
  return {.name = "bench tsp", .app = sub, .run = [args] { return Run(*args); }};
}

}  // namespace scanplan::cli
