#include "flight_space.h"

#include <fmt/format.h>

#include <cmath>
#include <cstdint>
#include <tuple>
#include <unordered_set>
#include <utility>
#include <vector>

#include "scanplan/geometry/primitives.h"

namespace scanplan::cli {

void AddFlightSpaceOptions(CLI::App& sub, FlightSpaceArgs& args) {
  sub.add_option("--resolution", args.resolution_m, "Flight-zone cell size, m")
      ->capture_default_str();
  sub.add_option("--min-height", args.min_height_m,
                 "Lowest flight height (ENU z), m (default: the model's lowest point)");
  sub.add_option("--max-height", args.max_height_m, "Highest flight height (ENU z), m")
      ->capture_default_str();
  sub.add_option("--free-space", args.free_space,
                 "free_space.ply from scanplan recon: fly only where the photos saw through");
  sub.add_option("--cloud-margin", args.cloud_margin_m,
                 "A point cloud's points are kept this much farther than the clearance, m")
      ->capture_default_str();
}

StatusOr<TriangleMesh> ObstaclesOf(const std::variant<TriangleMesh, PointCloud>& surface,
                                   double margin_m) {
  if (const auto* mesh = std::get_if<TriangleMesh>(&surface)) {
    TriangleMesh obstacles;
    obstacles.positions = mesh->positions;
    obstacles.triangles = mesh->triangles;
    return obstacles;
  }
  if (!(margin_m > 0.0) || !std::isfinite(margin_m)) {
    return InvalidArgumentError(fmt::format(
        "--cloud-margin = {} must be > 0 metres (a point cloud's points become obstacles of that "
        "size)",
        margin_m));
  }
  const PointCloud& cloud = std::get<PointCloud>(surface);
  // One point per cell of the margin: the octahedra of the others would lie
  // within the margin of it.
  struct Hash {
    size_t operator()(const std::tuple<int64_t, int64_t, int64_t>& k) const {
      return std::hash<int64_t>()(std::get<0>(k) * 73856093 ^ std::get<1>(k) * 19349663 ^
                                  std::get<2>(k) * 83492791);
    }
  };
  std::unordered_set<std::tuple<int64_t, int64_t, int64_t>, Hash> taken;
  std::vector<Eigen::Vector3d> kept;
  for (const Eigen::Vector3d& p : cloud.positions) {
    const auto key = std::make_tuple(static_cast<int64_t>(std::floor(p.x() / margin_m)),
                                     static_cast<int64_t>(std::floor(p.y() / margin_m)),
                                     static_cast<int64_t>(std::floor(p.z() / margin_m)));
    if (taken.insert(key).second) kept.push_back(p);
  }
  return MakeOctahedra(kept, margin_m);
}

StatusOr<std::unique_ptr<FlightSpace>> MakeFlightSpace(const TriangleMesh& obstacles,
                                                       const Polygon2d& roi, double clearance_m,
                                                       const Eigen::Vector3d& home,
                                                       const FlightSpaceArgs& args) {
  auto space = std::make_unique<FlightSpace>();
  ASSIGN_OR_RETURN(space->caster, RayCaster::Build(obstacles));
  if (args.min_height_m && !std::isfinite(*args.min_height_m)) {
    return InvalidArgumentError(
        fmt::format("--min-height = {} must be a finite height, metres", *args.min_height_m));
  }
  space->region =
      FlightRegion{.roi = roi,
                   .z_min_m = args.min_height_m.value_or(space->caster->bounding_box().min().z()),
                   .z_max_m = args.max_height_m};
  space->zone_options.clearance_m = clearance_m;
  space->zone_options.resolution_m = args.resolution_m;
  if (!args.free_space.empty()) {
    StatusOr<FreeSpace> read_or = ReadFreeSpace(args.free_space);
    if (!read_or.ok()) return read_or.status().WithContext("--free-space");
    FreeSpace read = *std::move(read_or);
    space->free_space = std::move(read);
    const FreeSpace* free = &*space->free_space;
    // The column over home is known free too: the drone took off there and
    // climbed it (a home on the ground is never inside the carved volume).
    space->known_free = [free, home](const Eigen::Vector3d& p) {
      return (p.z() >= home.z() && (p - home).head<2>().norm() <= kHomeColumnRadiusM) ||
             free->IsKnownFree(p);
    };
  }
  return space;
}

}  // namespace scanplan::cli
