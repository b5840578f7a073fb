// Preview mesh (Delaunay + visibility min cut) time and size for 10k and
// 100k sparse points: points on the surface of a 4 x 3 x 2 m box with 5 mm
// Gaussian noise, 20 cameras on a ring 6 m out and 2 m up plus 4 above, each
// point seen by 3-5 of the cameras that face it (chosen at random). Counters:
// tetrahedra, free tetrahedra, rays, surface triangles, seconds per step and
// the process's peak resident memory (VmHWM, MiB; a high-water mark over the
// whole run, so the 100k figure includes the 10k one).

#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <numbers>
#include <string>

#include "scanplan/recon/preview_mesher.h"
#include "scanplan/util/random.h"

namespace scanplan {
namespace {

double PeakResidentMib() {
  std::ifstream status("/proc/self/status");
  std::string line;
  while (std::getline(status, line)) {
    if (line.rfind("VmHWM:", 0) == 0) return std::stod(line.substr(6)) / 1024.0;
  }
  return 0.0;
}

PreviewMeshInput BoxInput(int num_points) {
  PreviewMeshInput input;
  const Eigen::Vector3d half(2.0, 1.5, 1.0);
  Random random(42);
  for (int k = 0; k < 20; ++k) {
    const double angle = 2.0 * std::numbers::pi * k / 20.0;
    input.camera_centers_in_world.emplace_back(6.0 * std::cos(angle), 6.0 * std::sin(angle), 2.0);
  }
  for (int k = 0; k < 4; ++k) {
    input.camera_centers_in_world.emplace_back(k < 2 ? -1.0 : 1.0, k % 2 ? -1.0 : 1.0, 5.0);
  }
  // Face areas decide how many points each face gets.
  const double areas[3] = {4 * half.y() * half.z(), 4 * half.x() * half.z(),
                           4 * half.x() * half.y()};
  const double total = 2 * (areas[0] + areas[1] + areas[2]);
  for (int i = 0; i < num_points; ++i) {
    double pick = random.Uniform() * total;
    int axis = 0;
    while (axis < 2 && pick >= 2 * areas[axis]) pick -= 2 * areas[axis++];
    const double sign = pick < areas[axis] ? -1.0 : 1.0;
    Eigen::Vector3d p;
    Eigen::Vector3d normal = Eigen::Vector3d::Zero();
    for (int a = 0; a < 3; ++a) p[a] = random.Uniform(-half[a], half[a]);
    p[axis] = sign * half[axis];
    normal[axis] = sign;
    p += 0.005 * Eigen::Vector3d(random.Normal(), random.Normal(), random.Normal());
    std::vector<uint32_t> facing;
    for (size_t c = 0; c < input.camera_centers_in_world.size(); ++c) {
      if ((input.camera_centers_in_world[c] - p).normalized().dot(normal) > 0.2) {
        facing.push_back(static_cast<uint32_t>(c));
      }
    }
    const size_t want = std::min<size_t>(facing.size(), 3 + random.UniformInt(3));
    for (size_t k = 0; k < want; ++k) {  // partial Fisher-Yates
      std::swap(facing[k], facing[k + random.UniformInt(facing.size() - k)]);
    }
    facing.resize(want);
    std::sort(facing.begin(), facing.end());
    input.points_in_world.push_back(p);
    input.visibility.push_back(facing);
  }
  return input;
}

void BM_PreviewMesh(benchmark::State& state) {
  const PreviewMeshInput input = BoxInput(static_cast<int>(state.range(0)));
  PreviewMeshResult result;
  for (auto _ : state) {
    StatusOr<PreviewMeshResult> built = BuildPreviewMesh(input);
    if (!built.ok()) {
      state.SkipWithError(built.status().ToString().c_str());
      return;
    }
    result = std::move(built).value();
    benchmark::DoNotOptimize(result.mesh.triangles.data());
  }
  state.counters["points"] = static_cast<double>(result.num_points);
  state.counters["tetrahedra"] = static_cast<double>(result.num_tetrahedra);
  state.counters["free_tetrahedra"] = static_cast<double>(result.num_free_tetrahedra);
  state.counters["rays"] = static_cast<double>(result.num_rays);
  state.counters["triangles"] = static_cast<double>(result.mesh.num_triangles());
  state.counters["s_delaunay"] = result.seconds_delaunay;
  state.counters["s_rays"] = result.seconds_rays;
  state.counters["s_cut"] = result.seconds_cut;
  state.counters["peak_rss_mib"] = PeakResidentMib();
}
BENCHMARK(BM_PreviewMesh)->Arg(10'000)->Arg(100'000)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
}  // namespace scanplan

BENCHMARK_MAIN();
