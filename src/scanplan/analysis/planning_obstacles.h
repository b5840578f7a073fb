#pragma once

// What planned flights keep the clearance from: the preview mesh and the
// sparse points around it. A preview mesh bridges the gaps between points
// and lacks thin parts (a wall's crest, eaves) that the points still hold,
// and the points themselves stop short of a surface's edge and below its
// crest; so each point becomes a small octahedron, points at an edge grow
// more outward, and the tops rise.

#include <Eigen/Core>
#include <optional>
#include <vector>

#include "scanplan/geometry/mesh.h"

namespace scanplan {

// Callers pass the points seen in at least this many photos: COLMAP's
// two-view points are its least certain (one floated 7 m over a take-off
// point), and one would close a passage for nothing.
inline constexpr int kObstacleMinTrackLength = 3;

// Which points the flights keep clear of, and how far.
struct PlanningObstacleOptions {
  // The octahedra's inradius, metres, >= 0; 0: the preview mesh alone.
  double point_margin_m = 0.5;
  // Octahedra reaching over this point's height closer than
  // column_radius_m to its vertical are left out: the take-off column,
  // which the scene setup checked clear.
  std::optional<Eigen::Vector3d> clear_column;
  double column_radius_m = 0.0;
  // Past the edges of the points (analysis/point_edges.h: a wall's top row,
  // a roof's last row), more octahedra out to this distance, one every
  // point_margin_m (at most 8) along the way the surface goes on, metres,
  // >= 0; 0: none.
  double edge_extension_m = 1.5;
  // The octahedra of the tops (analysis/point_edges.h: points whose
  // neighbours lie below them) stretched this far upward
  // (MakeRisingOctahedra), metres, >= 0; 0: not stretched.
  double rise_m = 1.5;
};

// The obstacles: the preview's triangles (positions and triangles only), an
// octahedron of inradius point_margin_m around each of `points` (risen by
// rise_m over the tops), and past the edge points among them octahedra at
// point_margin_m, 2 point_margin_m, ... up to edge_extension_m outward (at
// most 8, evenly spaced); none of these when the margin is 0. Edges and
// tops are judged among all `points`, before the take-off column is
// cleared. `points` must be finite (a model's points seen often enough).
// Deterministic: the octahedra in the points' order.
TriangleMesh PlanningObstacles(const TriangleMesh& preview,
                               const std::vector<Eigen::Vector3d>& points,
                               const PlanningObstacleOptions& options);

}  // namespace scanplan
