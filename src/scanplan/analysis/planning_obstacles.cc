#include "scanplan/analysis/planning_obstacles.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include "scanplan/analysis/point_edges.h"
#include "scanplan/geometry/primitives.h"
#include "scanplan/util/check.h"
#include "scanplan/util/log.h"

namespace scanplan {

TriangleMesh PlanningObstacles(const TriangleMesh& preview,
                               const std::vector<Eigen::Vector3d>& points,
                               const PlanningObstacleOptions& options) {
  TriangleMesh obstacles;
  obstacles.positions = preview.positions;
  obstacles.triangles = preview.triangles;
  if (options.point_margin_m > 0.0) {
    // Octahedra whose column (centre to centre + rise) reaches over home's
    // height inside the take-off column are left out.
    const auto in_column = [&options](const Eigen::Vector3d& centre, double rise) {
      return options.clear_column && centre.z() + rise > options.clear_column->z() &&
             (centre - *options.clear_column).head<2>().norm() < options.column_radius_m;
    };
    PointEdges found;
    if (options.edge_extension_m > 0.0 || options.rise_m > 0.0) {
      // The points are finite (the contract) and the options the defaults,
      // so this cannot fail.
      StatusOr<PointEdges> edges = FindPointEdges(points);
      SCANPLAN_CHECK(edges.ok()) << edges.status().ToString();
      found = std::move(*edges);
    }
    std::vector<bool> is_top(points.size(), false);
    if (options.rise_m > 0.0) {
      for (const size_t i : found.tops) is_top[i] = true;
    }
    std::vector<Eigen::Vector3d> tops;
    std::vector<Eigen::Vector3d> rest;
    for (size_t i = 0; i < points.size(); ++i) {
      if (is_top[i]) {
        if (!in_column(points[i], options.rise_m)) tops.push_back(points[i]);
      } else if (!in_column(points[i], 0.0)) {
        rest.push_back(points[i]);
      }
    }
    const size_t num_rest = rest.size();
    if (options.edge_extension_m > 0.0) {
      // One octahedron every point_margin_m, at most 8 per edge point (a
      // tiny margin would otherwise make millions).
      const int steps = std::clamp(
          static_cast<int>(std::ceil(options.edge_extension_m / options.point_margin_m - 1e-9)), 1,
          8);
      const double step = options.edge_extension_m / steps;
      for (const PointEdge& edge : found.edges) {
        for (int k = 1; k <= steps; ++k) {
          const Eigen::Vector3d centre = points[edge.index] + (k * step) * edge.outward;
          if (!in_column(centre, 0.0)) rest.push_back(centre);
        }
      }
    }
    LogDebug("planning obstacles: {} points, {} tops risen {} m, {} edges grown {} octahedra",
             points.size(), tops.size(), options.rise_m, found.edges.size(),
             rest.size() - num_rest);
    obstacles.Append(MakeRisingOctahedra(tops, options.point_margin_m, options.rise_m));
    obstacles.Append(MakeOctahedra(rest, options.point_margin_m));
  }
  return obstacles;
}

}  // namespace scanplan
