#pragma once

// Simple 2D polygons in the ground plane: regions of interest (ROI) for
// surveys, and the clipping of survey sweep lines against them.
//
// Frame: local ENU x (east), y (north), metres. A polygon is the closed ring
// of its vertices in order; the last vertex connects back to the first, so
// the first vertex is NOT repeated at the end. Either orientation is
// accepted. Only simple polygons (no self-intersections, no holes) are
// valid ROIs; see ValidateRoi. All functions are pure and thread-safe.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <optional>
#include <utility>
#include <vector>

#include "scanplan/geometry/mesh.h"
#include "scanplan/util/status.h"

namespace scanplan {

struct Polygon2d {
  std::vector<Eigen::Vector2d> vertices;  // ENU x, y in metres; implicitly closed

  size_t size() const { return vertices.size(); }
  // The axis-aligned rectangle [xmin, xmax] x [ymin, ymax], counter-clockwise
  // from (xmin, ymin). A rectangle with xmin >= xmax or ymin >= ymax gives a
  // degenerate polygon that ValidateRoi rejects.
  static Polygon2d Rectangle(double xmin, double ymin, double xmax, double ymax);
};

enum class Orientation {
  kCounterClockwise,  // positive signed area
  kClockwise,         // negative signed area
  kDegenerate,        // zero area (fewer than 3 vertices, collinear, ...)
};

// Signed area by the shoelace formula, square metres: positive for
// counter-clockwise rings. 0 for fewer than 3 vertices. For a
// self-intersecting ring the lobes count with opposite signs (a symmetric
// bow-tie gives 0).
double SignedArea(const Polygon2d& polygon);

// The orientation from the sign of SignedArea (exactly 0 -> kDegenerate).
Orientation PolygonOrientation(const Polygon2d& polygon);

// Area centroid (first moments / area). For a zero-area polygon the mean of
// the vertices; for no vertices (0, 0).
Eigen::Vector2d Centroid(const Polygon2d& polygon);

// Axis-aligned bounding box of the vertices; empty (isEmpty()) for no vertices.
Eigen::AlignedBox2d BoundingBox(const Polygon2d& polygon);

// Point-in-polygon by the even-odd crossing rule with half-open edges, so
// points exactly on the boundary may go either way (consistently for
// neighbouring polygons). Works for concave and self-intersecting rings;
// false for fewer than 3 vertices.
bool Contains(const Polygon2d& polygon, const Eigen::Vector2d& point);

// Distance from `point` to the polygon's area: 0 inside (Contains), else to
// the nearest edge. +inf for no vertices.
double DistanceToPolygon(const Polygon2d& polygon, const Eigen::Vector2d& point);

// The first pair of non-adjacent edges (i < j; edge i joins vertex i and
// vertex i + 1 mod n) that intersect or touch, and for adjacent edges one
// folding back onto the other (overlapping collinearly); nullopt when the
// ring is simple. O(n^2) segment tests: fine for hand-drawn ROIs with tens
// or hundreds of vertices, not for large GIS polygons. Exact orientation
// tests on doubles (no tolerance).
std::optional<std::pair<int, int>> FindSelfIntersection(const Polygon2d& polygon);
inline bool IsSimple(const Polygon2d& polygon) { return !FindSelfIntersection(polygon); }

// OK when `roi` is usable as a survey region: >= 3 vertices, all finite,
// no vertex equal to the next (repeated) and no vertex whose two edges are
// collinear and fold back (degenerate spike), non-zero area, simple (no
// self-intersection). Otherwise INVALID_ARGUMENT naming the vertex or the
// edges ("edges 0 (vertex 0 -> 1) and 2 (vertex 2 -> 3) intersect") with a
// hint. Collinear vertices on a straight edge are allowed.
Status ValidateRoi(const Polygon2d& roi);

// Convex hull (Andrew's monotone chain), counter-clockwise, without
// collinear points; starts at the lowest-x (then lowest-y) vertex. Fewer
// than 3 distinct points give those points.
Polygon2d ConvexHull(const Polygon2d& polygon);

// A closed parameter interval [t_begin, t_end] along a line, t_begin <= t_end.
struct LineInterval {
  double t_begin = 0.0;
  double t_end = 0.0;
};

// The parts of the line `origin + t * direction` (direction need not be unit; a
// zero or non-finite one is a bug and CHECK-fails) inside the polygon, as
// sorted, disjoint intervals of t. A convex polygon gives at most one interval,
// a concave one possibly several (an L-shape cut through both arms gives two).
// Degenerate cases follow a half-open rule: vertices exactly on the line count
// as lying to its right, which is the same as clipping the line shifted
// infinitesimally to its left (the side of +90 degrees from `direction`). So a
// line through a vertex gives the limit from the left, and a line along an edge
// gives that edge when the polygon lies to the left of it and nothing when it
// lies to the right. Touching intervals are merged, zero-length ones dropped.
// Empty for fewer than 3 vertices. Meant for simple polygons; a self-
// intersecting ring gives its even-odd interior. O(n log n) for n vertices.
std::vector<LineInterval> ClipLine(const Polygon2d& polygon, const Eigen::Vector2d& origin,
                                   const Eigen::Vector2d& direction);

// Union of closed intervals: sorted by t_begin, overlapping or touching
// ones merged (gaps <= `merge_gap` closed). Pure helper for clipping.
std::vector<LineInterval> MergeIntervals(std::vector<LineInterval> intervals,
                                         double merge_gap = 0.0);

// The triangles of `mesh` whose centroid (x, y) lies inside `polygon`, with
// their materials; every vertex is kept, so indices stay valid. What a scan
// measures of a scene whose ground reaches far past its ROI.
TriangleMesh CropByCentroid(const TriangleMesh& mesh, const Polygon2d& polygon);

}  // namespace scanplan
