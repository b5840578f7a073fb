#pragma once

// What `plan` and `views` share about where the drone may fly: the surface
// the flight keeps clear of (a mesh, or a point cloud turned into
// obstacles), the flight region's options, and the flight zone built from
// them, so the views offer only positions the flight planner reaches.

#include <CLI/CLI.hpp>
#include <Eigen/Core>
#include <memory>
#include <optional>
#include <string>
#include <variant>

#include "scanplan/flight/flight_zone.h"
#include "scanplan/geometry/mesh.h"
#include "scanplan/geometry/raycaster.h"
#include "scanplan/recon/free_space.h"
#include "scanplan/util/status.h"

namespace scanplan::cli {

// The flight region's options, registered alike on both commands.
struct FlightSpaceArgs {
  double resolution_m = FlightZoneOptions{}.resolution_m;
  std::optional<double> min_height_m;  // default: the surface's lowest point
  double max_height_m = 120.0;
  std::string free_space;  // free_space.ply of scanplan recon
  // A point cloud's points become octahedra of this inradius (the flight
  // keeps the clearance plus this from each point), metres.
  double cloud_margin_m = 0.3;
};
void AddFlightSpaceOptions(CLI::App& sub, FlightSpaceArgs& args);

// The obstacles of a surface: a mesh as it is; a point cloud as one
// octahedron of inradius margin_m per cell of margin_m (the first point in
// each, in point order: denser points add triangles, not safety).
// INVALID_ARGUMENT for a margin that is not > 0 and finite, naming
// --cloud-margin.
StatusOr<TriangleMesh> ObstaclesOf(const std::variant<TriangleMesh, PointCloud>& surface,
                                   double margin_m);

// What the flight zone is built from, kept alive together: the caster over
// the obstacles, the free space read from --free-space, the zone.
struct FlightSpace {
  std::unique_ptr<RayCaster> caster;
  std::optional<FreeSpace> free_space;
  PointPredicate known_free;
  FlightRegion region;
  FlightZoneOptions zone_options;
};
// The region over `roi` and the heights of `args` (the obstacles' lowest
// point when --min-height is unset), the caster over `obstacles`, and the
// free space with the column over `home` (ENU metres). Errors: RayCaster::Build's; ReadFreeSpace's;
// a non-finite height ("--min-height = ..."). The radius of the column over home that counts as
// known free with
// --free-space (the take-off climb), metres.
inline constexpr double kHomeColumnRadiusM = 1.0;
StatusOr<std::unique_ptr<FlightSpace>> MakeFlightSpace(const TriangleMesh& obstacles,
                                                       const Polygon2d& roi, double clearance_m,
                                                       const Eigen::Vector3d& home,
                                                       const FlightSpaceArgs& args);

}  // namespace scanplan::cli
