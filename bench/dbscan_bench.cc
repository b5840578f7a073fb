// Dbscan (DBSCAN + MaxPoints + MaxAngle, src/scanplan/clustering/dbscan.h)
// on building-scale point sets of ~100k and ~1M points (Arg 0 and 1).
//
// Scene: a grid of 20 m x 20 m x 15 m boxes ("buildings", 10 m apart), with
// points uniform on their roofs and four walls at 4 points per m^2 (0.5 m
// spacing, what the vertices of too-large triangles look like), each with
// its face's outward normal, plus 5 % noise points uniform in the volume
// with random normals. With the default epsilon of 1.5 m a surface point has
// ~28 neighbours. Built once per size, outside the timed loop.
//
// BM_Dbscan uses DbscanOptions{} (max_points 400, max_angle 45 deg);
// BM_DbscanPlain the same epsilon and min_points without the extensions
// (max_points 0, max_angle 180), i.e. classic DBSCAN. One thread.
// "items_per_second" is input points per second.

#include <benchmark/benchmark.h>

#include <array>
#include <cmath>
#include <map>
#include <vector>

#include "scanplan/clustering/dbscan.h"
#include "scanplan/util/check.h"
#include "scanplan/util/random.h"

namespace scanplan {
namespace {

constexpr double kDensityPerM2 = 4.0;
constexpr double kNoiseFraction = 0.05;

std::vector<ClusterPoint> BuildingScene(int64_t target_points, uint64_t seed) {
  const double width = 20.0;
  const double height = 15.0;
  const double pitch = 30.0;  // 20 m building + 10 m street
  const double area = width * width + 4.0 * width * height;
  const auto surface_points =
      static_cast<int64_t>(static_cast<double>(target_points) * (1.0 - kNoiseFraction));
  const auto per_building = static_cast<int64_t>(area * kDensityPerM2);
  const auto buildings = (surface_points + per_building - 1) / per_building;
  const auto side = static_cast<int64_t>(std::ceil(std::sqrt(static_cast<double>(buildings))));

  Random random(seed);
  std::vector<ClusterPoint> points;
  points.reserve(static_cast<size_t>(target_points));
  for (int64_t b = 0; b < buildings && static_cast<int64_t>(points.size()) < surface_points; ++b) {
    const int64_t row = b / side;
    const int64_t column = b % side;
    const Eigen::Vector3d corner(pitch * static_cast<double>(column),
                                 pitch * static_cast<double>(row), 0.0);
    for (int64_t k = 0; k < per_building; ++k) {
      // Pick a face with probability proportional to its area.
      const double pick = random.Uniform(0.0, area);
      const double u = random.Uniform();
      const double v = random.Uniform();
      Eigen::Vector3d position;
      Eigen::Vector3d normal;
      if (pick < width * width) {  // roof
        position = {u * width, v * width, height};
        normal = {0, 0, 1};
      } else {
        const int wall = static_cast<int>((pick - width * width) / (width * height));
        const double along = u * width;
        const double up = v * height;
        switch (wall) {
          case 0:
            position = {along, 0, up};
            normal = {0, -1, 0};
            break;
          case 1:
            position = {width, along, up};
            normal = {1, 0, 0};
            break;
          case 2:
            position = {along, width, up};
            normal = {0, 1, 0};
            break;
          default:
            position = {0, along, up};
            normal = {-1, 0, 0};
            break;
        }
      }
      points.push_back({.position = corner + position, .normal = normal, .weight = 1.0});
    }
  }
  const double extent = pitch * static_cast<double>(side);
  while (static_cast<int64_t>(points.size()) < target_points) {
    const Eigen::Vector3d position(random.Uniform(0, extent), random.Uniform(0, extent),
                                   random.Uniform(0, height + 5.0));
    const Eigen::Vector3d normal(random.Normal(), random.Normal(), random.Normal() + 1e-3);
    points.push_back({.position = position, .normal = normal, .weight = 1.0});
  }
  return points;
}

const std::vector<ClusterPoint>& Scene(int size_index) {
  static std::map<int, std::vector<ClusterPoint>> cache;
  auto it = cache.find(size_index);
  if (it == cache.end()) {
    const int64_t count = size_index == 0 ? 100'000 : 1'000'000;
    it = cache.emplace(size_index, BuildingScene(count, 1)).first;
  }
  return it->second;
}

void RunDbscan(benchmark::State& state, const DbscanOptions& options) {
  const std::vector<ClusterPoint>& points = Scene(static_cast<int>(state.range(0)));
  size_t clusters = 0;
  int noise = 0;
  for (auto _ : state) {
    StatusOr<DbscanResult> result = Dbscan(points, options);
    SCANPLAN_CHECK_OK(result.status());
    clusters = result->clusters.size();
    noise = result->num_noise;
    benchmark::DoNotOptimize(result);
  }
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(points.size()));
  state.counters["points"] = static_cast<double>(points.size());
  state.counters["clusters"] = static_cast<double>(clusters);
  state.counters["noise"] = noise;
}

void BM_Dbscan(benchmark::State& state) { RunDbscan(state, DbscanOptions{}); }
void BM_DbscanPlain(benchmark::State& state) {
  RunDbscan(state, DbscanOptions{.max_points = 0, .max_angle_deg = 180.0});
}

BENCHMARK(BM_Dbscan)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_DbscanPlain)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace scanplan

BENCHMARK_MAIN();
