#pragma once

// The edges of a sparse point cloud, and which way the surface goes on past
// them. A sparse model's points stop short of a surface's true edge: SIFT
// features on a silhouette (a wall's crest against the ground below, a
// roof's eaves) are not stable across views, so few are matched there. The
// scan loop measured 1.2-1.4 m of surface past the last point: the temple's
// roof edge (nearest point 2.89 m from a flight 1.76 m from the truth) and
// the castle's parapet (2.72 m, 1.76 m). The flight planner grows its
// obstacles past these edges (pipeline/scan_loop.h, edge_extension_m).
//
// A point is on an edge when the centroid of its neighbours lies well to
// one side of it, in the surface's plane: for points spread evenly over a
// half-disc the centroid is 0.64 times the mean neighbour distance from the
// half-disc's centre, for a full disc it is at the centre. The direction
// away from the centroid, in the tangent plane of the neighbours (their
// least principal axis is the normal), is where the surface probably goes
// on: up for a wall's top row, out for a roof's last row, diagonally out at
// a corner. A point is a top when its neighbours' centroid lies below it by
// as much (not projected on the plane): a wall's top row, a parapet's last
// points over the wall walk, a ridge; a top's surface may go on upward
// whatever its neighbours' plane.
//
//        . . . . . *  -> outward       * edge point: its neighbours' centroid
//        . . . . . *                     o lies inland, the surface goes on
//        . . . . o *                     the other way
//
// Written here, not taken from a library: CGAL estimates normals and sharp
// features (vcm_is_on_feature_edge) but not the open boundary of a cloud,
// and PCL (which has BoundaryEstimation) is not among the dependencies; the
// test is a few lines over nanoflann's neighbours and Eigen's eigen solver.
//
// Frames and units: any metric frame. Deterministic; no threads.

#include <Eigen/Core>
#include <cstddef>
#include <span>
#include <vector>

#include "scanplan/util/status.h"

namespace scanplan {

struct PointEdgeOptions {
  // Neighbours looked at per point, >= 3.
  int neighbours = 12;
  // Neighbours farther than this are not counted, metres, > 0; a point
  // with fewer than min_neighbours within it is not judged (an isolated
  // point has no surface to go on).
  double max_neighbour_distance_m = 2.0;
  int min_neighbours = 6;
  // An edge point's centroid shift, in the tangent plane, is at least this
  // times the mean neighbour distance, in (0, 1): 0.64 on a straight edge of
  // an even cloud, about 0 inside it.
  double min_shift = 0.4;

  // OK, or INVALID_ARGUMENT naming "PointEdgeOptions::field = value".
  Status Check() const;
};

struct PointEdge {
  size_t index = 0;         // into the points given
  Eigen::Vector3d outward;  // unit, in the neighbours' tangent plane
};

struct PointEdges {
  std::vector<PointEdge> edges;  // index order
  std::vector<size_t> tops;      // indices, ascending
};

// The edge and top points of `points`. Errors: options.Check();
// INVALID_ARGUMENT naming the first non-finite point.
StatusOr<PointEdges> FindPointEdges(std::span<const Eigen::Vector3d> points,
                                    const PointEdgeOptions& options = {});

}  // namespace scanplan
