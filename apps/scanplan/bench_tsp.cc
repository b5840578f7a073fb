// scanplan bench tsp FILE.tsp | --grid WxH | --circle N | --random N
//     [--method local|christofides|mst] [--time-limit-s S] [--max-rounds R]
//     [--seed N] [--open] [--optimal L] [--bound [--bound-iterations M]] [--json]
//
// Solves one instance with the tour solver (scanplan/tour/tsp.h) and prints
// its name, size, tour length and solve time; with a known optimum also the
// gap; with --bound the Held-Karp lower bound (scanplan/tour/lower_bound.h)
// and the gap to it, which is at least the gap to the (unknown) optimum. The optimum comes from
// --optimal, or from optimal_values.txt in the .tsp file's folder (shared/data/tsplib lists its 8
// instances), or, for the constructed instances, from geometry:
//   --grid WxH   W x H points of unit spacing; the optimal closed tour is
//                W*H when W*H is even, W*H - 1 + sqrt(2) when odd (W, H >= 2);
//                the optimal open path from a corner is W*H - 1
//   --circle N   N points evenly on a circle of radius 100; the optimal tour
//                is the polygon, N * 200 sin(pi / N); the open path one chord
//                less
//   --random N   N points uniform in the square [0, 1000) x [0, 1000)
//                (scanplan::Random seeded by --seed, x then y per point),
//                real Euclidean distances (not EUC_2D rounded); no known
//                optimum, use --bound. --seed also seeds the solver's kicks.
// --bound with --open bounds the open path by the closed-tour bound of the
// matrix extended by one node at cost 0 from every node (a tour through it
// is a Hamiltonian path with free ends, at most the path from node 0).
// "seconds" is the solver's wall-clock time (reading the file excluded),
// "bound_seconds" the bound's. is the solver's wall-clock time (reading the file excluded).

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
#include "flag_names.h"
#include "scanplan/io/json_fields.h"
#include "scanplan/tour/lower_bound.h"
#include "scanplan/tour/tsp.h"
#include "scanplan/tour/tsplib.h"
#include "scanplan/util/random.h"
#include "scanplan/util/timer.h"

namespace scanplan::cli {
namespace {

namespace fs = std::filesystem;

struct BenchTspArgs {
  std::string file;
  std::string grid;
  int circle = 0;
  int random = 0;
  std::string method = "local";
  double time_limit_s = TourOptions{}.time_limit_s;
  int64_t max_rounds = TourOptions{}.max_rounds;
  uint64_t seed = TourOptions{}.seed;
  bool open = false;
  std::optional<double> optimal;
  bool bound = false;
  int bound_iterations = HeldKarpBoundOptions{}.max_iterations;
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

StatusOr<Instance> RandomInstance(int n, uint64_t seed) {
  if (n < 3 || n > 20000) {
    return InvalidArgumentError(fmt::format("--random: {} points; expected 3..20000", n));
  }
  Random random(seed);
  std::vector<Eigen::Vector2d> points;
  for (int i = 0; i < n; ++i) {
    const double x = random.Uniform(0.0, 1000.0);
    const double y = random.Uniform(0.0, 1000.0);
    points.emplace_back(x, y);
  }
  return Instance{.name = fmt::format("random{}_seed{}", n, seed), .costs = EuclideanCosts(points)};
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
  const int sources =
      !args.file.empty() + !args.grid.empty() + (args.circle != 0) + (args.random != 0);
  if (sources != 1) {
    return InvalidArgumentError(
        "bench tsp: give exactly one instance: FILE.tsp, --grid WxH, --circle N or --random N");
  }
  const HeldKarpBoundOptions bound_options{.max_iterations = args.bound_iterations};
  if (args.bound && !bound_options.Check().ok()) {
    return InvalidArgumentError(fmt::format("--bound-iterations = {}: {}", args.bound_iterations,
                                            bound_options.Check().message()));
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
  } else if (args.circle != 0) {
    ASSIGN_OR_RETURN(instance, CircleInstance(args.circle));
  } else {
    ASSIGN_OR_RETURN(instance, RandomInstance(args.random, args.seed));
  }
  std::optional<double> optimal = args.open ? instance.optimal_open : instance.optimal_closed;
  if (args.optimal) optimal = *args.optimal;
  ASSIGN_OR_RETURN(const TourResult result, SolveTour(instance.costs, options));

  const Eigen::Index n = instance.costs.rows();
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
  if (args.bound) {
    const Timer timer;
    CostMatrix bounded = instance.costs;
    if (!options.closed) bounded.conservativeResizeLike(CostMatrix::Zero(n + 1, n + 1));
    ASSIGN_OR_RETURN(const HeldKarpBound bound, HeldKarpLowerBound(bounded, bound_options));
    out["lower_bound"] = bound.bound;
    out["gap_to_bound_percent"] =
        bound.bound > 0 ? 100.0 * (result.length / bound.bound - 1.0) : 0.0;
    out["bound_iterations"] = bound.iterations;
    out["bound_seconds"] = timer.ElapsedSeconds();
  }
  if (args.json) {
    fmt::print("{}\n", JsonText(out, 2));
  } else {
    for (const auto& [key, value] : out.items()) fmt::print("{}: {}\n", key, JsonText(value));
  }
  return OkStatus();
}

FlagNames BenchTspFlagNames() {
  // What the library's messages call this command's flags (flag_names.h).
  return {{"max_rounds", "--max-rounds"}, {"time_limit_s", "--time-limit-s"}};
}

}  // namespace

Command AddBenchTsp(CLI::App& bench) {
  auto args = std::make_shared<BenchTspArgs>();
  CLI::App* sub = bench.add_subcommand(
      "tsp", "The tour solver on a TSPLIB instance or a constructed one (grid, circle)");
  sub->add_option("file", args->file, "TSPLIB .tsp file (TYPE TSP)");
  sub->add_option("--grid", args->grid, "Instead of a file: a WxH grid of unit spacing");
  sub->add_option("--circle", args->circle, "Instead of a file: N points on a circle");
  sub->add_option("--random", args->random,
                  "Instead of a file: N uniform points in a 1000 x 1000 square (seed: --seed)");
  sub->add_option("--method", args->method, "local, christofides or mst")
      ->check(CLI::IsMember({"local", "christofides", "mst"}))
      ->capture_default_str();
  sub->add_option("--time-limit-s", args->time_limit_s,
                  "Local search time limit, seconds (0 = none)")
      ->capture_default_str();
  sub->add_option("--max-rounds", args->max_rounds, "Local search kicks (0 = unlimited)")
      ->capture_default_str();
  sub->add_option("--seed", args->seed,
                  "Seed of the local search's kicks (and of --random's points)")
      ->capture_default_str();
  sub->add_flag("--open", args->open, "An open path from node 1 instead of a closed tour");
  sub->add_option("--optimal", args->optimal, "Known optimal length, for the gap");
  sub->add_flag("--bound", args->bound,
                "Also the Held-Karp lower bound and the tour's gap to it (an upper bound on "
                "the gap to the optimum)");
  sub->add_option("--bound-iterations", args->bound_iterations, "Subgradient iterations of --bound")
      ->capture_default_str();
  sub->add_flag("--json", args->json, "Print JSON");
  return {.name = "bench tsp",
          .app = sub,
          .run = NamingFlags([args] { return Run(*args); }, BenchTspFlagNames())};
}

}  // namespace scanplan::cli
