#pragma once

// Surface targets: the points with normals that clustering (thesis 2.3.2)
// groups into look-at points and view planning (2.3.3) photographs. They
// come either from the deficient triangles of a preview mesh
// (deficiency.h) or, in full-coverage mode without a mesh, from every point
// of a point cloud.
//
// Frames and units: those of the input (local ENU metres, z up). Both
// functions are reentrant; TargetsFromPointCloud runs on all OpenMP threads
// and gives the same result for any thread count.

#include <Eigen/Core>
#include <vector>

#include "scanplan/analysis/deficiency.h"
#include "scanplan/geometry/mesh.h"
#include "scanplan/util/status.h"

namespace scanplan {

// A piece of surface to photograph.
struct SurfaceTarget {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // on the surface, metres
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();   // unit, pointing to where it is seen from
  double area_m2 = 0;  // surface this target stands for, square metres
  int triangle = -1;   // index into DeficiencyResult::mesh; -1 for point-cloud targets
};

// One target per kDeficient triangle of `result.mesh` (kDetailed and
// kTextureless are left out), in triangle order: position = centroid,
// normal = unit triangle normal (counter-clockwise vertex order, so outwards
// for a mesh oriented as mesh.h says), area = triangle area. Zero-area
// triangles (FindDeficientSurface never outputs them) are skipped. Empty
// when nothing is deficient. `result.classes` must have one entry per
// triangle (CHECK).
std::vector<SurfaceTarget> TargetsFromDeficiency(const DeficiencyResult& result);

// Full-coverage mode with a point cloud (no triangles): every point is a
// target, in point order.
// - normal: the cloud's own normal when it has normals (normalised, oriented
//   as given; a zero normal is estimated as below); otherwise the direction
//   of least variance of the point and its k nearest neighbours (PCA,
//   nanoflann KD-tree, Eigen's self-adjoint eigensolver), oriented TOWARDS
//   `viewpoint_hint` (dot(normal, hint - position) >= 0; e.g. a point above
//   the scene for terrain and roofs, or the centre of a room scanned from
//   inside). When the hint lies in the tangent plane the sign makes the
//   first non-zero of z, y, x positive. Neighbourhoods that are all one
//   point get the unit direction to the hint ((0, 0, 1) if the hint is the
//   point); collinear ones get some normal perpendicular to the line.
// - area: pi * r_k^2 / k, with r_k the distance to the k-th nearest other
//   point (a disc of radius r_k holds about k points besides its centre, so
//   each stands for 1/k of it); a local estimate, per point.
// Neighbours at equal distance are chosen by the KD-tree, deterministically.
// Errors: INVALID_ARGUMENT for k < 3, fewer than k + 1 points or a
// non-finite viewpoint_hint; cloud.Validate()'s error (DATA_LOSS for a
// non-finite point, INVALID_ARGUMENT for a wrong attribute count).
StatusOr<std::vector<SurfaceTarget>> TargetsFromPointCloud(const PointCloud& cloud, int k,
                                                           const Eigen::Vector3d& viewpoint_hint);

}  // namespace scanplan
