#include "scanplan/mission/structure_scan.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "scanplan/geometry/drone_pose.h"
#include "scanplan/io/json_fields.h"
#include "scanplan/mission/pattern_math.h"
#include "scanplan/util/check.h"

namespace scanplan {
namespace {

using nlohmann::ordered_json;

constexpr double kTwoPi = 2.0 * std::numbers::pi;
// Ring waypoints closer than this along the ring are merged, metres.
constexpr double kMergeDistanceM = 1e-6;

double Cross(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return a.x() * b.y() - a.y() * b.x();
}

double PointSegmentDistance(const Eigen::Vector2d& p, const Eigen::Vector2d& a,
                            const Eigen::Vector2d& b) {
  const Eigen::Vector2d ab = b - a;
  const double length2 = ab.squaredNorm();
  const double t = length2 > 0.0 ? std::clamp((p - a).dot(ab) / length2, 0.0, 1.0) : 0.0;
  return (a + t * ab - p).norm();
}

// Distance between two closed segments in the plane: 0 when they cross,
// else the smallest endpoint-to-segment distance.
double SegmentSegmentDistance(const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                              const Eigen::Vector2d& c, const Eigen::Vector2d& d) {
  const double abc = Cross(b - a, c - a), abd = Cross(b - a, d - a);
  const double cda = Cross(d - c, a - c), cdb = Cross(d - c, b - c);
  if (((abc > 0.0 && abd < 0.0) || (abc < 0.0 && abd > 0.0)) &&
      ((cda > 0.0 && cdb < 0.0) || (cda < 0.0 && cdb > 0.0))) {
    return 0.0;
  }
  return std::min({PointSegmentDistance(a, c, d), PointSegmentDistance(b, c, d),
                   PointSegmentDistance(c, a, b), PointSegmentDistance(d, a, b)});
}

// Distance from the segment pq to the convex hull `hull` (counter-clockwise,
// >= 1 vertex), for p and q outside it (as ring points are).
double SegmentHullDistance(const Eigen::Vector2d& p, const Eigen::Vector2d& q,
                           const std::vector<Eigen::Vector2d>& hull) {
  if (hull.size() == 1) return PointSegmentDistance(hull[0], p, q);
  double best = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < hull.size(); ++i) {
    best = std::min(best, SegmentSegmentDistance(p, q, hull[i], hull[(i + 1) % hull.size()]));
  }
  return best;
}

// One piece of the offset curve: an arc of radius d around a hull vertex,
// or a hull edge moved out by d.
struct RingPiece {
  bool is_arc = false;
  Eigen::Vector2d anchor = Eigen::Vector2d::Zero();     // arc: the vertex; edge: its start vertex
  Eigen::Vector2d direction = Eigen::Vector2d::Zero();  // edge: unit, along the edge
  Eigen::Vector2d normal = Eigen::Vector2d::Zero();     // edge: unit, outward
  double start_angle_rad = 0.0;                         // arc: of the first radial
  double sweep_rad = 0.0;                               // arc: counter-clockwise, > 0
  double length_m = 0.0;
  double s_begin_m = 0.0;  // arc length of the piece start along the whole curve
};

// A point of a ring and the footprint point nearest to it (at distance d).
struct RingPoint {
  Eigen::Vector2d position = Eigen::Vector2d::Zero();
  Eigen::Vector2d nearest = Eigen::Vector2d::Zero();
};

// The offset curve of a convex hull at distance d, parametrised by arc
// length s in [0, length) counter-clockwise from the start of the arc at
// hull vertex 0:
//
//   arc(v0) -> edge(v0 v1) -> arc(v1) -> edge(v1 v2) -> ... -> edge(v_{n-1} v0)
class OffsetCurve {
 public:
  OffsetCurve(const std::vector<Eigen::Vector2d>& hull, double distance_m)
      : distance_m_(distance_m) {
    const size_t n = hull.size();
    if (n == 1) {
      AddPiece(RingPiece{.is_arc = true, .anchor = hull[0], .sweep_rad = kTwoPi});
      return;
    }
    // Outward normal of edge i (v_i -> v_{i+1}) of a counter-clockwise ring:
    // the edge direction turned clockwise.
    auto edge_direction = [&](size_t i) {
      return Eigen::Vector2d((hull[(i + 1) % n] - hull[i]).normalized());
    };
    auto outward = [](const Eigen::Vector2d& e) { return Eigen::Vector2d(e.y(), -e.x()); };
    for (size_t i = 0; i < n; ++i) {
      const Eigen::Vector2d before = outward(edge_direction((i + n - 1) % n));
      const Eigen::Vector2d direction = edge_direction(i);
      const Eigen::Vector2d after = outward(direction);
      // The exterior angle, in (0, pi) for a strictly convex hull; pi for the
      // two ends of a segment (where the cross product is +-0).
      double sweep = std::atan2(Cross(before, after), before.dot(after));
      if (sweep <= 0.0) sweep += kTwoPi;
      AddPiece(RingPiece{.is_arc = true,
                         .anchor = hull[i],
                         .start_angle_rad = std::atan2(before.y(), before.x()),
                         .sweep_rad = sweep});
      AddPiece(RingPiece{.is_arc = false,
                         .anchor = hull[i],
                         .direction = direction,
                         .normal = after,
                         .length_m = (hull[(i + 1) % n] - hull[i]).norm()});
    }
  }

  double length_m() const { return length_m_; }
  const std::vector<RingPiece>& Pieces() const { return pieces_; }

  // The point at arc length s (wrapped into [0, length)).
  RingPoint At(double s) const {
    s = std::fmod(s, length_m_);
    if (s < 0.0) s += length_m_;
    size_t i = 0;
    while (i + 1 < pieces_.size() && pieces_[i + 1].s_begin_m <= s) ++i;
    return AtLocal(pieces_[i], std::clamp(s - pieces_[i].s_begin_m, 0.0, pieces_[i].length_m));
  }

  // The arc length of the curve point nearest to `p` (the first such piece
  // on ties).
  double NearestArcLength(const Eigen::Vector2d& p) const {
    double best_distance = std::numeric_limits<double>::infinity(), best_s = 0.0;
    for (const RingPiece& piece : pieces_) {
      double t = 0.0;
      if (piece.is_arc) {
        const Eigen::Vector2d radial = p - piece.anchor;
        double offset = std::atan2(radial.y(), radial.x()) - piece.start_angle_rad;
        offset = std::fmod(offset, kTwoPi);
        if (offset < 0.0) offset += kTwoPi;
        if (offset <= piece.sweep_rad) {
          t = offset * distance_m_;
        } else {
          // Outside the arc's angle: the nearer end.
          t = (AtLocal(piece, 0.0).position - p).norm() <=
                      (AtLocal(piece, piece.length_m).position - p).norm()
                  ? 0.0
                  : piece.length_m;
        }
      } else {
        const Eigen::Vector2d start = piece.anchor + distance_m_ * piece.normal;
        t = std::clamp((p - start).dot(piece.direction), 0.0, piece.length_m);
      }
      const double distance = (AtLocal(piece, t).position - p).norm();
      if (distance < best_distance) {
        best_distance = distance;
        best_s = piece.s_begin_m + t;
      }
    }
    return best_s >= length_m_ ? 0.0 : best_s;
  }

 private:
  void AddPiece(RingPiece piece) {
    if (piece.is_arc) piece.length_m = piece.sweep_rad * distance_m_;
    piece.s_begin_m = length_m_;
    length_m_ += piece.length_m;
    pieces_.push_back(piece);
  }

  RingPoint AtLocal(const RingPiece& piece, double t) const {
    if (piece.is_arc) {
      const double angle = piece.start_angle_rad + t / distance_m_;
      return RingPoint{.position = piece.anchor +
                                   distance_m_ * Eigen::Vector2d(std::cos(angle), std::sin(angle)),
                       .nearest = piece.anchor};
    }
    const Eigen::Vector2d foot = piece.anchor + t * piece.direction;
    return RingPoint{.position = foot + distance_m_ * piece.normal, .nearest = foot};
  }

  double distance_m_ = 0.0;
  double length_m_ = 0.0;
  std::vector<RingPiece> pieces_;
};

// A waypoint of a ring: its arc length from the ring start and whether it
// takes a photo.
struct RingStop {
  double u_m = 0.0;
  bool capture = false;
};

// The stops of one ring (the same for every ring): `num_photos` captures at
// u = k L / num_photos, the piece boundaries, the points that split every
// arc into sub-arcs of at most `max_arc_rad`, and the closing point u = L;
// sorted, non-capture stops within kMergeDistanceM of another dropped.
std::vector<RingStop> RingStops(const OffsetCurve& curve, double start_s, int num_photos,
                                double max_arc_rad) {
  const double length = curve.length_m();
  std::vector<RingStop> stops;
  stops.reserve(num_photos + 16 * curve.Pieces().size());
  for (int k = 0; k < num_photos; ++k) {
    stops.push_back(RingStop{.u_m = length * k / num_photos, .capture = true});
  }
  auto add_breakpoint = [&](double s) {
    double u = std::fmod(s - start_s, length);
    if (u < 0.0) u += length;
    stops.push_back(RingStop{.u_m = u});
  };
  for (const RingPiece& piece : curve.Pieces()) {
    add_breakpoint(piece.s_begin_m);
    if (!piece.is_arc) continue;
    const int parts = std::max(1, static_cast<int>(NumGaps(piece.sweep_rad, max_arc_rad)));
    for (int j = 1; j < parts; ++j) add_breakpoint(piece.s_begin_m + piece.length_m * j / parts);
  }
  stops.push_back(RingStop{.u_m = length});
  // Captures first among equal u, so a merged breakpoint never displaces a photo.
  std::sort(stops.begin(), stops.end(), [](const RingStop& a, const RingStop& b) {
    return a.u_m < b.u_m || (a.u_m == b.u_m && a.capture && !b.capture);
  });
  std::vector<RingStop> merged;
  for (const RingStop& stop : stops) {
    if (!merged.empty() && stop.u_m - merged.back().u_m < kMergeDistanceM) {
      if (stop.capture && !merged.back().capture) merged.back() = stop;
      continue;
    }
    merged.push_back(stop);
  }
  // The closing point may have merged into a breakpoint just before it:
  // that stop becomes the closing point (a photo there stays a photo and
  // gets its own closing stop).
  if (merged.back().capture) {
    merged.push_back(RingStop{.u_m = length});
  } else {
    merged.back().u_m = length;
  }
  return merged;
}

// Rings and photos per ring for a horizontal and vertical spacing.
struct Layout {
  double photo_spacing_max_m = 0.0;
  double ring_spacing_max_m = 0.0;
  double num_photos_per_ring = 0.0;
  double num_rings = 0.0;
  double Total() const { return num_photos_per_ring * num_rings; }
};

Layout LayoutForSpacing(double ring_length_m, double span_m, double photo_spacing_m,
                        double ring_spacing_m) {
  return Layout{.photo_spacing_max_m = photo_spacing_m,
                .ring_spacing_max_m = ring_spacing_m,
                .num_photos_per_ring = std::max(1.0, NumGaps(ring_length_m, photo_spacing_m)),
                .num_rings = span_m > 0.0 ? NumGaps(span_m, ring_spacing_m) + 1.0 : 1.0};
}

// The densest layout with spacings c * (footprint_h, footprint_v) and at
// most `target` photos. The total is non-increasing in c, and the smallest
// feasible c is where the ring count or the photo count per ring steps
// down: for R rings and P = floor(target / R) photos per ring, c =
// max(span / ((R - 1) v), L / (P h)); the smallest such c over R wins.
Layout LayoutForTarget(double ring_length_m, double span_m, double footprint_h_m,
                       double footprint_v_m, int target) {
  std::optional<Layout> best;
  double best_scale = std::numeric_limits<double>::infinity();
  const int min_rings = span_m > 0.0 ? 2 : 1;
  const int max_rings = span_m > 0.0 ? target : 1;
  for (int rings = min_rings; rings <= max_rings; ++rings) {
    const int photos = target / rings;
    if (photos < 1) break;
    double scale = ring_length_m / (photos * footprint_h_m);
    if (rings >= 2) scale = std::max(scale, span_m / ((rings - 1) * footprint_v_m));
    const Layout layout =
        LayoutForSpacing(ring_length_m, span_m, scale * footprint_h_m, scale * footprint_v_m);
    if (layout.Total() <= target && scale < best_scale) {
      best_scale = scale;
      best = layout;
    }
  }
  // R = min_rings with P = target / R always fits (Check() makes target >= min_rings).
  SCANPLAN_CHECK(best.has_value()) << "no structure-scan layout for " << target << " photos";
  return *best;
}

ordered_json OptionsJson(const StructureScanOptions& o) {
  return ordered_json{
      {"distance_m", OptionalJson(o.distance_m)},
      {"gsd_m_per_px", OptionalJson(o.gsd_m_per_px)},
      {"bottom_height_m", o.bottom_height_m},
      {"top_height_m", o.top_height_m},
      {"front_overlap", o.front_overlap},
      {"side_overlap", o.side_overlap},
      {"target_photos", o.target_photos ? ordered_json(*o.target_photos) : ordered_json(nullptr)},
      {"transit_height_m", o.transit_height_m},
      {"speed_mps", o.speed_mps},
      {"min_distance_m", o.min_distance_m},
      {"max_photos", o.max_photos}};
}

Status NotFinite(const char* field, double value) {
  return InvalidArgumentError(
      fmt::format("StructureScanOptions::{} = {} must be finite", field, value));
}

}  // namespace

StatusOr<Polygon2d> StructureFootprint(const TriangleMesh& mesh, const Polygon2d& roi,
                                       double ground_height_m, double min_height_above_ground_m) {
  RETURN_IF_ERROR(ValidateRoi(roi).WithContext("structure footprint ROI"));
  if (!std::isfinite(ground_height_m)) {
    return InvalidArgumentError(
        fmt::format("structure footprint: ground_height_m = {} must be finite", ground_height_m));
  }
  if (!(min_height_above_ground_m >= 0.0 && std::isfinite(min_height_above_ground_m))) {
    return InvalidArgumentError(fmt::format(
        "structure footprint: min_height_above_ground_m = {} must be >= 0 and finite (metres "
        "above the ground plane; e.g. 0.5 to skip the ground itself)",
        min_height_above_ground_m));
  }
  const double threshold_z = ground_height_m + min_height_above_ground_m;
  Polygon2d points;
  size_t num_inside = 0;
  double highest_z = -std::numeric_limits<double>::infinity();
  for (const Eigen::Vector3d& p : mesh.positions) {
    if (!p.allFinite() || !Contains(roi, p.head<2>())) continue;
    ++num_inside;
    highest_z = std::max(highest_z, p.z());
    if (p.z() > threshold_z) points.vertices.push_back(p.head<2>());
  }
  if (points.vertices.empty()) {
    return InvalidArgumentError(fmt::format(
        "structure footprint: none of the mesh's {} vertices inside the ROI ({} of them) is "
        "higher than ground_height_m + min_height_above_ground_m = {} (highest: {}); check the "
        "ROI is drawn around the structure and the ground height is right",
        mesh.num_vertices(), num_inside, threshold_z,
        num_inside > 0 ? fmt::format("z = {}", highest_z) : std::string("none")));
  }
  return ConvexHull(points);
}

Status StructureScanOptions::Check() const {
  if (distance_m.has_value() == gsd_m_per_px.has_value()) {
    return InvalidArgumentError(fmt::format(
        "StructureScanOptions: exactly one of distance_m and gsd_m_per_px must be set, {}",
        distance_m ? fmt::format("but both are (distance_m = {}, gsd_m_per_px = {})", *distance_m,
                                 *gsd_m_per_px)
                   : std::string("but neither is")));
  }
  if (distance_m && !(*distance_m > 0.0 && std::isfinite(*distance_m))) {
    return InvalidArgumentError(
        fmt::format("StructureScanOptions::distance_m = {} must be > 0 (metres from the footprint)",
                    *distance_m));
  }
  if (gsd_m_per_px && !(*gsd_m_per_px > 0.0 && std::isfinite(*gsd_m_per_px))) {
    return InvalidArgumentError(fmt::format(
        "StructureScanOptions::gsd_m_per_px = {} must be > 0 (metres per pixel, e.g. 0.005)",
        *gsd_m_per_px));
  }
  if (!std::isfinite(bottom_height_m)) return NotFinite("bottom_height_m", bottom_height_m);
  if (!std::isfinite(top_height_m)) return NotFinite("top_height_m", top_height_m);
  if (top_height_m < bottom_height_m) {
    return InvalidArgumentError(fmt::format(
        "StructureScanOptions::top_height_m = {} must be >= bottom_height_m = {} (ENU z of the "
        "highest and lowest ring; equal gives one ring)",
        top_height_m, bottom_height_m));
  }
  for (const auto& [name, value] :
       {std::pair{"front_overlap", front_overlap}, std::pair{"side_overlap", side_overlap}}) {
    if (!(value > 0.0 && value < 1.0)) {
      return InvalidArgumentError(fmt::format(
          "StructureScanOptions::{} = {} must be in (0, 1) (a fraction; 0.7 means 70 %)", name,
          value));
    }
  }
  if (!(max_photos >= 1)) {
    return InvalidArgumentError(
        fmt::format("StructureScanOptions::max_photos = {} must be >= 1", max_photos));
  }
  if (target_photos) {
    const int min_rings = top_height_m > bottom_height_m ? 2 : 1;
    if (*target_photos < min_rings) {
      return InvalidArgumentError(fmt::format(
          "StructureScanOptions::target_photos = {} must be >= {} (one photo on each of the {} "
          "rings from bottom_height_m = {} to top_height_m = {})",
          *target_photos, min_rings, min_rings, bottom_height_m, top_height_m));
    }
    if (*target_photos > max_photos) {
      return InvalidArgumentError(
          fmt::format("StructureScanOptions::target_photos = {} must be <= max_photos = {}",
                      *target_photos, max_photos));
    }
  }
  if (!std::isfinite(transit_height_m)) return NotFinite("transit_height_m", transit_height_m);
  if (transit_height_m < top_height_m) {
    return InvalidArgumentError(fmt::format(
        "StructureScanOptions::transit_height_m = {} must be >= top_height_m = {}: the transit "
        "to and from the rings must clear everything (give the survey's flight height)",
        transit_height_m, top_height_m));
  }
  if (!(speed_mps > 0.0 && std::isfinite(speed_mps))) {
    return InvalidArgumentError(fmt::format(
        "StructureScanOptions::speed_mps = {} must be > 0 (metres per second)", speed_mps));
  }
  if (!(min_distance_m >= 0.0 && std::isfinite(min_distance_m))) {
    return InvalidArgumentError(fmt::format(
        "StructureScanOptions::min_distance_m = {} must be >= 0 and finite", min_distance_m));
  }
  return OkStatus();
}

StatusOr<Mission> PlanStructureScan(const Polygon2d& footprint, const Camera& camera,
                                    const Eigen::Vector3d& home,
                                    const StructureScanOptions& options) {
  RETURN_IF_ERROR(options.Check());
  if (footprint.vertices.empty()) {
    return InvalidArgumentError(
        "structure scan: the footprint has no vertices; give the polygon around the structure "
        "(e.g. from StructureFootprint)");
  }
  for (size_t i = 0; i < footprint.size(); ++i) {
    if (!footprint.vertices[i].allFinite()) {
      return InvalidArgumentError(
          fmt::format("structure scan: footprint vertex {} ({}, {}) is not finite", i,
                      footprint.vertices[i].x(), footprint.vertices[i].y()));
    }
  }
  RETURN_IF_ERROR(camera.Validate().WithContext("structure scan camera"));
  if (!home.allFinite()) {
    return InvalidArgumentError(fmt::format("structure scan home ({}, {}, {}) is not finite",
                                            home.x(), home.y(), home.z()));
  }
  if (options.transit_height_m < home.z()) {
    return InvalidArgumentError(fmt::format(
        "StructureScanOptions::transit_height_m = {} is below home (z = {}); the transit must "
        "climb from home over everything",
        options.transit_height_m, home.z()));
  }

  // Scan distance from the GSD: GSD = distance / focal_px.
  const double distance_m =
      options.distance_m ? *options.distance_m : camera.DistanceForGsd(*options.gsd_m_per_px);
  if (!(distance_m >= options.min_distance_m) || !std::isfinite(distance_m)) {
    return InvalidArgumentError(fmt::format(
        "{} is below StructureScanOptions::min_distance_m = {}; ask for a coarser GSD or a "
        "larger distance, or lower min_distance_m",
        options.gsd_m_per_px
            ? fmt::format("StructureScanOptions::gsd_m_per_px = {} needs a scan distance of "
                          "{:.3f} m with this camera, which",
                          *options.gsd_m_per_px, distance_m)
            : fmt::format("StructureScanOptions::distance_m = {}", distance_m),
        options.min_distance_m));
  }
  const Polygon2d hull = ConvexHull(footprint);
  const OffsetCurve curve(hull.vertices, distance_m);
  const double ring_length_m = curve.length_m();

  // A level photo facing a wall d away: image x horizontal, y vertical.
  const double footprint_h_m = distance_m * camera.width / camera.FocalLengthX();
  const double footprint_v_m = distance_m * camera.height / camera.FocalLengthY();
  const double span_m = options.top_height_m - options.bottom_height_m;
  const Layout layout =
      options.target_photos
          ? LayoutForTarget(ring_length_m, span_m, footprint_h_m, footprint_v_m,
                            *options.target_photos)
          : LayoutForSpacing(ring_length_m, span_m, footprint_h_m * (1.0 - options.front_overlap),
                             footprint_v_m * (1.0 - options.side_overlap));
  if (layout.Total() > options.max_photos) {
    return InvalidArgumentError(fmt::format(
        "the structure scan needs {} rings x {} photos = {} photos, more than "
        "StructureScanOptions::max_photos = {}; lower the overlaps, scan from farther away, set "
        "target_photos, or raise max_photos",
        layout.num_rings, layout.num_photos_per_ring, layout.Total(), options.max_photos));
  }
  const int num_rings = static_cast<int>(layout.num_rings);
  const int photos_per_ring = static_cast<int>(layout.num_photos_per_ring);
  std::vector<double> ring_heights_m;
  ring_heights_m.reserve(num_rings);
  for (int k = 0; k < num_rings; ++k) {
    ring_heights_m.push_back(k + 1 == num_rings
                                 ? options.top_height_m
                                 : options.bottom_height_m + span_m * k / (num_rings - 1));
  }

  // The ring's stops, from the ring point nearest home.
  const double start_s = curve.NearestArcLength(home.head<2>());
  const double max_arc_rad = 2.0 * std::acos(1.0 - kStructureScanMaxSag);
  const std::vector<RingStop> stops = RingStops(curve, start_s, photos_per_ring, max_arc_rad);
  std::vector<RingPoint> points;
  std::vector<double> yaws_deg;
  for (const RingStop& stop : stops) {
    const RingPoint point = curve.At(start_s + stop.u_m);
    const Eigen::Vector2d look = point.nearest - point.position;
    points.push_back(point);
    yaws_deg.push_back(YawPitchFromDirection(Eigen::Vector3d(look.x(), look.y(), 0.0)).yaw_deg);
  }
  double min_ring_distance_m = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i + 1 < points.size(); ++i) {
    min_ring_distance_m =
        std::min(min_ring_distance_m,
                 SegmentHullDistance(points[i].position, points[i + 1].position, hull.vertices));
  }

  const Eigen::Vector2d start_xy = points.front().position;
  const double transit_z = options.transit_height_m;
  auto transit = [&](const Eigen::Vector2d& xy, double yaw_deg) {
    return Waypoint{.position_in_enu = {xy.x(), xy.y(), transit_z},
                    .yaw_deg = yaw_deg,
                    .gimbal_pitch_deg = 0.0,
                    .capture = false,
                    .speed_mps = options.speed_mps,
                    .kind = "transit"};
  };
  const bool over_home = transit_z > home.z();
  const bool start_is_home = (start_xy - home.head<2>()).norm() <= 1e-9;
  Flight flight;
  if (over_home) flight.waypoints.push_back(transit(home.head<2>(), yaws_deg.front()));
  if (transit_z > options.bottom_height_m && !(over_home && start_is_home)) {
    flight.waypoints.push_back(transit(start_xy, yaws_deg.front()));
  }
  for (const double z : ring_heights_m) {
    for (size_t i = 0; i < stops.size(); ++i) {
      const RingPoint& point = points[i];
      flight.waypoints.push_back(Waypoint{
          .position_in_enu = {point.position.x(), point.position.y(), z},
          .yaw_deg = yaws_deg[i],
          .gimbal_pitch_deg = 0.0,
          .capture = stops[i].capture,
          .speed_mps = options.speed_mps,
          .look_at_in_enu = stops[i].capture ? std::optional<Eigen::Vector3d>(Eigen::Vector3d(
                                                   point.nearest.x(), point.nearest.y(), z))
                                             : std::nullopt,
          .kind = "structure"});
    }
  }
  if (transit_z > options.top_height_m) {
    flight.waypoints.push_back(transit(start_xy, yaws_deg.back()));
  }
  if (over_home && !start_is_home) {
    flight.waypoints.push_back(transit(home.head<2>(), yaws_deg.back()));
  }

  Mission mission{.home_in_enu = home, .camera = camera};
  mission.flights.push_back(std::move(flight));

  const double photo_spacing_m = ring_length_m / photos_per_ring;
  const double ring_spacing_m = num_rings > 1 ? span_m / (num_rings - 1) : 0.0;
  ordered_json footprint_json = ordered_json::array();
  for (const Eigen::Vector2d& p : hull.vertices) footprint_json.push_back({p.x(), p.y()});
  ordered_json scan{
      {"distance_m", distance_m},
      {"gsd_m_per_px", camera.GsdAtDistance(distance_m)},
      {"photo_footprint_horizontal_m", footprint_h_m},
      {"photo_footprint_vertical_m", footprint_v_m},
      {"ring_length_m", ring_length_m},
      {"photos_per_ring", photos_per_ring},
      {"photo_spacing_m", photo_spacing_m},
      {"num_rings", num_rings},
      {"ring_spacing_m", ring_spacing_m},
      {"ring_heights_m", ring_heights_m},
      {"front_overlap_achieved", 1.0 - photo_spacing_m / footprint_h_m},
      {"side_overlap_achieved",
       num_rings > 1 ? ordered_json(1.0 - ring_spacing_m / footprint_v_m) : ordered_json(nullptr)},
      {"num_photos", mission.NumCaptures()},
      {"min_ring_distance_m", min_ring_distance_m},
      {"path_length_m", mission.PathLengthM()}};
  mission.metadata = ordered_json{
      {"generator", "structure_scan"},
      {"safety",
       "safe only if nothing outside the footprint stands within distance_m of it between the "
       "bottom and top ring heights, nothing inside it reaches beyond it, and transit_height_m "
       "clears everything between home and the rings; clearance is not checked here"},
      {"options", OptionsJson(options)},
      {"footprint", footprint_json},
      {"structure_scan", scan}};
  if (const Status valid = mission.Validate(); !valid.ok()) {
    return InternalError("the planned structure scan is invalid (a bug): " + valid.message());
  }
  return mission;
}

}  // namespace scanplan
