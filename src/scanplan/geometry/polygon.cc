#include "scanplan/geometry/polygon.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace scanplan {
namespace {

// z of the cross product (b - a) x (c - a): > 0 when c is left of a -> b.
double Orient(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c) {
  return (b.x() - a.x()) * (c.y() - a.y()) - (b.y() - a.y()) * (c.x() - a.x());
}

int Sign(double v) { return (v > 0.0) - (v < 0.0); }

// c lies in the bounding box of segment a-b (used once c is known collinear).
bool InSegmentBox(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c) {
  return std::min(a.x(), b.x()) <= c.x() && c.x() <= std::max(a.x(), b.x()) &&
         std::min(a.y(), b.y()) <= c.y() && c.y() <= std::max(a.y(), b.y());
}

// Closed segments p1-p2 and q1-q2 share at least one point.
bool SegmentsIntersect(const Eigen::Vector2d& p1, const Eigen::Vector2d& p2,
                       const Eigen::Vector2d& q1, const Eigen::Vector2d& q2) {
  const int d1 = Sign(Orient(q1, q2, p1));
  const int d2 = Sign(Orient(q1, q2, p2));
  const int d3 = Sign(Orient(p1, p2, q1));
  const int d4 = Sign(Orient(p1, p2, q2));
  if (d1 * d2 < 0 && d3 * d4 < 0) return true;
  return (d1 == 0 && InSegmentBox(q1, q2, p1)) || (d2 == 0 && InSegmentBox(q1, q2, p2)) ||
         (d3 == 0 && InSegmentBox(p1, p2, q1)) || (d4 == 0 && InSegmentBox(p1, p2, q2));
}

const Eigen::Vector2d& Vertex(const Polygon2d& polygon, size_t i) {
  return polygon.vertices[i % polygon.size()];
}

// Adjacent edges a -> b -> c fold back onto each other (collinear, c back
// towards a): the ring has a zero-width spike at b.
bool FoldsBack(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c) {
  return Orient(a, b, c) == 0.0 && (b - a).dot(c - b) < 0.0;
}

std::string EdgeName(const Polygon2d& polygon, int i) {
  return fmt::format("{} (vertex {} -> {})", i, i, (i + 1) % static_cast<int>(polygon.size()));
}

std::string PointText(const Eigen::Vector2d& p) { return fmt::format("({}, {})", p.x(), p.y()); }

}  // namespace

Polygon2d Polygon2d::Rectangle(double xmin, double ymin, double xmax, double ymax) {
  return Polygon2d{.vertices = {{xmin, ymin}, {xmax, ymin}, {xmax, ymax}, {xmin, ymax}}};
}

double SignedArea(const Polygon2d& polygon) {
  const size_t n = polygon.size();
  if (n < 3) return 0.0;
  // Shoelace relative to the first vertex, which keeps the sum accurate for
  // ROIs far from the ENU origin.
  const Eigen::Vector2d& o = polygon.vertices[0];
  double twice_area = 0.0;
  for (size_t i = 1; i + 1 < n; ++i)
    twice_area += Orient(o, polygon.vertices[i], polygon.vertices[i + 1]);
  return 0.5 * twice_area;
}

Orientation PolygonOrientation(const Polygon2d& polygon) {
  const double area = SignedArea(polygon);
  if (area > 0.0) return Orientation::kCounterClockwise;
  if (area < 0.0) return Orientation::kClockwise;
  return Orientation::kDegenerate;
}

Eigen::Vector2d Centroid(const Polygon2d& polygon) {
  const size_t n = polygon.size();
  if (n == 0) return Eigen::Vector2d::Zero();
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const Eigen::Vector2d& v : polygon.vertices) mean += v;
  mean /= static_cast<double>(n);
  const double area = SignedArea(polygon);
  if (n < 3 || area == 0.0) return mean;
  // Triangle fan from the first vertex: sum of (area_i * centroid_i) / area.
  const Eigen::Vector2d& o = polygon.vertices[0];
  Eigen::Vector2d moment = Eigen::Vector2d::Zero();
  for (size_t i = 1; i + 1 < n; ++i) {
    const Eigen::Vector2d& a = polygon.vertices[i];
    const Eigen::Vector2d& b = polygon.vertices[i + 1];
    moment += 0.5 * Orient(o, a, b) * (o + a + b) / 3.0;
  }
  return moment / area;
}

Eigen::AlignedBox2d BoundingBox(const Polygon2d& polygon) {
  Eigen::AlignedBox2d box;
  for (const Eigen::Vector2d& v : polygon.vertices) box.extend(v);
  return box;
}

bool Contains(const Polygon2d& polygon, const Eigen::Vector2d& point) {
  const size_t n = polygon.size();
  if (n < 3) return false;
  bool inside = false;
  for (size_t i = 0, j = n - 1; i < n; j = i++) {
    const Eigen::Vector2d& a = polygon.vertices[j];
    const Eigen::Vector2d& b = polygon.vertices[i];
    // Half-open in y: an edge counts when the point's y is in [min, max).
    if ((a.y() > point.y()) != (b.y() > point.y())) {
      const double x = a.x() + (point.y() - a.y()) * (b.x() - a.x()) / (b.y() - a.y());
      if (point.x() < x) inside = !inside;
    }
  }
  return inside;
}

double DistanceToPolygon(const Polygon2d& polygon, const Eigen::Vector2d& point) {
  if (Contains(polygon, point)) return 0.0;
  double best = std::numeric_limits<double>::infinity();
  const size_t n = polygon.size();
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d& a = polygon.vertices[i];
    const Eigen::Vector2d ab = polygon.vertices[(i + 1) % n] - a;
    const double t =
        ab.squaredNorm() > 0.0 ? std::clamp((point - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0) : 0.0;
    best = std::min(best, (a + t * ab - point).norm());
  }
  return best;
}

std::optional<std::pair<int, int>> FindSelfIntersection(const Polygon2d& polygon) {
  const int n = static_cast<int>(polygon.size());
  if (n < 3) return std::nullopt;
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector2d& p1 = Vertex(polygon, i);
    const Eigen::Vector2d& p2 = Vertex(polygon, i + 1);
    for (int j = i + 1; j < n; ++j) {
      const Eigen::Vector2d& q1 = Vertex(polygon, j);
      const Eigen::Vector2d& q2 = Vertex(polygon, j + 1);
      const bool adjacent_after = j == i + 1;             // shares p2 == q1
      const bool adjacent_before = i == 0 && j == n - 1;  // shares q2 == p1
      if (adjacent_after || adjacent_before) {
        // Adjacent edges always share their common vertex; they are bad only
        // when they overlap, i.e. fold back. (For a triangle every pair is
        // adjacent both ways; either check finds the fold.)
        if (adjacent_after && FoldsBack(p1, p2, q2)) return std::pair(i, j);
        if (adjacent_before && FoldsBack(q1, q2, p2)) return std::pair(i, j);
        continue;
      }
      if (SegmentsIntersect(p1, p2, q1, q2)) return std::pair(i, j);
    }
  }
  return std::nullopt;
}

Status ValidateRoi(const Polygon2d& roi) {
  const int n = static_cast<int>(roi.size());
  if (n < 3) {
    return InvalidArgumentError(fmt::format(
        "ROI has {} vertices; a polygon needs at least 3 (give them in order around the area)", n));
  }
  for (int i = 0; i < n; ++i) {
    if (!roi.vertices[i].allFinite()) {
      return InvalidArgumentError(
          fmt::format("ROI vertex {} {} is not finite", i, PointText(roi.vertices[i])));
    }
  }
  for (int i = 0; i < n; ++i) {
    const int next = (i + 1) % n;
    if (roi.vertices[i] == roi.vertices[next]) {
      return InvalidArgumentError(fmt::format(
          "ROI vertices {} and {} are the same point {}; remove the repeated vertex{}", i, next,
          PointText(roi.vertices[i]),
          next == 0 ? " (the ring closes by itself: do not repeat the first vertex at the end)"
                    : ""));
    }
  }
  bool collinear = true;
  for (int i = 2; i < n && collinear; ++i) {
    collinear = Orient(roi.vertices[0], roi.vertices[1], roi.vertices[i]) == 0.0;
  }
  if (collinear) {
    return InvalidArgumentError(
        "ROI has zero area (all vertices on one line); give a polygon that encloses the area");
  }
  for (int i = 0; i < n; ++i) {
    const int prev = (i + n - 1) % n;
    if (FoldsBack(roi.vertices[prev], roi.vertices[i], Vertex(roi, i + 1))) {
      return InvalidArgumentError(fmt::format(
          "ROI vertex {} {} is a degenerate spike: its edges to vertices {} and {} fold back onto "
          "each other; remove it",
          i, PointText(roi.vertices[i]), prev, (i + 1) % n));
    }
  }
  if (const auto crossing = FindSelfIntersection(roi)) {
    return InvalidArgumentError(fmt::format(
        "ROI edges {} and {} intersect: the polygon is not simple (self-intersecting, e.g. a "
        "bow-tie); order the vertices around the boundary",
        EdgeName(roi, crossing->first), EdgeName(roi, crossing->second)));
  }
  // A simple ring with non-collinear vertices has non-zero area; this only
  // guards against rounding.
  if (SignedArea(roi) == 0.0) {
    return InvalidArgumentError("ROI has zero area; give a polygon that encloses the area");
  }
  return OkStatus();
}

Polygon2d ConvexHull(const Polygon2d& polygon) {
  std::vector<Eigen::Vector2d> points = polygon.vertices;
  std::sort(points.begin(), points.end(), [](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  points.erase(std::unique(points.begin(), points.end()), points.end());
  if (points.size() < 3) return Polygon2d{.vertices = points};
  // Monotone chain: lower hull left to right, then upper hull right to left,
  // popping every turn that is not strictly counter-clockwise.
  std::vector<Eigen::Vector2d> hull(2 * points.size());
  size_t k = 0;
  for (const Eigen::Vector2d& p : points) {
    while (k >= 2 && Orient(hull[k - 2], hull[k - 1], p) <= 0.0) --k;
    hull[k++] = p;
  }
  for (size_t i = points.size() - 1, lower = k + 1; i-- > 0;) {
    const Eigen::Vector2d& p = points[i];
    while (k >= lower && Orient(hull[k - 2], hull[k - 1], p) <= 0.0) --k;
    hull[k++] = p;
  }
  hull.resize(k - 1);  // the last point repeats the first
  return Polygon2d{.vertices = hull};
}

std::vector<LineInterval> MergeIntervals(std::vector<LineInterval> intervals, double merge_gap) {
  std::sort(intervals.begin(), intervals.end(), [](const LineInterval& a, const LineInterval& b) {
    return a.t_begin < b.t_begin || (a.t_begin == b.t_begin && a.t_end < b.t_end);
  });
  std::vector<LineInterval> merged;
  for (const LineInterval& interval : intervals) {
    if (!merged.empty() && interval.t_begin <= merged.back().t_end + merge_gap) {
      merged.back().t_end = std::max(merged.back().t_end, interval.t_end);
    } else {
      merged.push_back(interval);
    }
  }
  return merged;
}

std::vector<LineInterval> ClipLine(const Polygon2d& polygon, const Eigen::Vector2d& origin,
                                   const Eigen::Vector2d& direction) {
  SCANPLAN_CHECK(direction.allFinite() && direction.squaredNorm() > 0.0)
      << "ClipLine direction (" << direction.x() << ", " << direction.y() << ")";
  const size_t n = polygon.size();
  if (n < 3) return {};
  // Signed side of each vertex, cross(direction, v - origin): > 0 is left.
  // An edge crosses the line when exactly one end is strictly left; a
  // vertex on the line counts as right (the half-open rule), so every
  // crossing is counted once and the crossings pair up as enter/leave.
  std::vector<double> side(n);
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d d = polygon.vertices[i] - origin;
    side[i] = direction.x() * d.y() - direction.y() * d.x();
  }
  const double inv_length2 = 1.0 / direction.squaredNorm();
  std::vector<double> crossings;
  for (size_t i = 0; i < n; ++i) {
    const size_t j = (i + 1) % n;
    if ((side[i] > 0.0) == (side[j] > 0.0)) continue;
    // The crossing point a + s (b - a) with s = side_a / (side_a - side_b),
    // then its parameter along the line.
    const Eigen::Vector2d& a = polygon.vertices[i];
    const Eigen::Vector2d& b = polygon.vertices[j];
    const double s = side[i] / (side[i] - side[j]);
    const Eigen::Vector2d point = a + s * (b - a);
    crossings.push_back((point - origin).dot(direction) * inv_length2);
  }
  std::sort(crossings.begin(), crossings.end());
  SCANPLAN_CHECK(crossings.size() % 2 == 0) << "odd number of crossings " << crossings.size();
  std::vector<LineInterval> intervals;
  for (size_t i = 0; i + 1 < crossings.size(); i += 2) {
    if (crossings[i + 1] > crossings[i]) {
      intervals.push_back(LineInterval{.t_begin = crossings[i], .t_end = crossings[i + 1]});
    }
  }
  return MergeIntervals(std::move(intervals));
}

TriangleMesh CropByCentroid(const TriangleMesh& mesh, const Polygon2d& polygon) {
  TriangleMesh part = mesh;
  part.triangles.clear();
  part.triangle_materials.clear();
  for (size_t t = 0; t < mesh.triangles.size(); ++t) {
    const Eigen::Vector3i& f = mesh.triangles[t];
    const Eigen::Vector3d centroid =
        (mesh.positions[f[0]] + mesh.positions[f[1]] + mesh.positions[f[2]]) / 3.0;
    if (!Contains(polygon, centroid.head<2>())) continue;
    part.triangles.push_back(f);
    if (!mesh.triangle_materials.empty())
      part.triangle_materials.push_back(mesh.triangle_materials[t]);
  }
  return part;
}

}  // namespace scanplan
