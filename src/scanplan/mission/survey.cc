#include "scanplan/mission/survey.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <string>
#include <utility>
#include <vector>

#include "scanplan/geometry/drone_pose.h"
#include "scanplan/io/json_fields.h"
#include "scanplan/mission/pattern_math.h"

namespace scanplan {
namespace {

using nlohmann::ordered_json;

constexpr double kDegToRad = std::numbers::pi / 180.0;

double NormalizeDeg360(double deg) {
  deg = std::fmod(deg, 360.0);
  if (deg < 0.0) deg += 360.0;
  if (deg >= 360.0) deg -= 360.0;
  return deg;
}

// The sweep frame of a heading: u along the lines, v across (to the left).
struct SweepFrame {
  Eigen::Vector2d along;
  Eigen::Vector2d across;

  static SweepFrame ForHeading(double heading_deg) {
    const double h = heading_deg * kDegToRad;
    const Eigen::Vector2d along(std::sin(h), std::cos(h));
    return SweepFrame{.along = along, .across = Eigen::Vector2d(-along.y(), along.x())};
  }
  double U(const Eigen::Vector2d& p) const { return p.dot(along); }
  double V(const Eigen::Vector2d& p) const { return p.dot(across); }
  Eigen::Vector2d Point(double u, double v) const { return u * along + v * across; }
};

// The extent along u of the part of the ROI with lo <= v <= hi.
//
// The projection of a region equals the projection of its boundary, and the
// boundary of ROI n strip is made of the ROI edges' parts inside the strip
// plus pieces of the two strip lines; so the extent is the union of the
// clipped edges' u ranges and the ROI's intervals on the two strip lines
// (each clipped as nudged into the strip: ClipLine takes the line shifted
// to its left, hence the reversed direction for the upper line).
//
//   v=hi  - - -+=======+- - - - - -+====+- -   strip lines: ClipLine
//              |       |           |    |      edges inside: their u range
//   v=lo  - - -+=======+- - - - - -+====+- -
//              |<--- piece 1 --->| |<-2->|
std::vector<LineInterval> StripExtent(const Polygon2d& roi, const SweepFrame& frame, double lo,
                                      double hi) {
  std::vector<LineInterval> parts = ClipLine(roi, frame.Point(0.0, lo), frame.along);
  for (const LineInterval& interval : ClipLine(roi, frame.Point(0.0, hi), -frame.along)) {
    parts.push_back(LineInterval{.t_begin = -interval.t_end, .t_end = -interval.t_begin});
  }
  const size_t n = roi.size();
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d& a = roi.vertices[i];
    const Eigen::Vector2d& b = roi.vertices[(i + 1) % n];
    const double va = frame.V(a), vb = frame.V(b);
    double s0 = 0.0, s1 = 1.0;  // the part a + s (b - a), s in [s0, s1], inside the strip
    if (va == vb) {
      if (va < lo || va > hi) continue;
    } else {
      double sl = (lo - va) / (vb - va), sh = (hi - va) / (vb - va);
      if (sl > sh) std::swap(sl, sh);
      s0 = std::max(s0, sl);
      s1 = std::min(s1, sh);
      if (s0 > s1) continue;
    }
    const double u0 = frame.U(a + s0 * (b - a)), u1 = frame.U(a + s1 * (b - a));
    parts.push_back(LineInterval{.t_begin = std::min(u0, u1), .t_end = std::max(u0, u1)});
  }
  return MergeIntervals(std::move(parts));
}

// What a lawn-mower pass needs: the line direction, spacings and margins.
struct LawnMowerSpec {
  double heading_deg = 0.0;                         // of the lines, clockwise from north
  double line_spacing_m = 0.0;                      // across track, > 0
  double photo_spacing_m = 0.0;                     // along track, > 0
  double margin_across_m = 0.0;                     // extra reach beyond the ROI across track
  double margin_along_m = 0.0;                      // extension of each piece at both ends
  Eigen::Vector2d shift = Eigen::Vector2d::Zero();  // added to every position
};

struct LawnMowerLine {
  std::vector<Eigen::Vector2d> positions;  // in flying order
  double travel_heading_deg = 0.0;
};

struct LawnMower {
  std::vector<LawnMowerLine> lines;
  size_t num_photos = 0;
};

// Photo u coordinates of one line (all its pieces), ascending.
std::vector<double> LinePhotoCoordinates(const std::vector<LineInterval>& pieces, double spacing) {
  std::vector<double> us;
  for (const LineInterval& piece : pieces) {
    // Equal gaps of exactly `spacing`, centred on the piece, so the first
    // and last photo sit at or beyond its ends.
    const double gaps = NumGaps(piece.t_end - piece.t_begin, spacing);
    const double start = 0.5 * (piece.t_begin + piece.t_end) - 0.5 * gaps * spacing;
    for (int k = 0; k <= static_cast<int>(gaps); ++k) us.push_back(start + k * spacing);
  }
  return us;
}

// The boustrophedon over `roi`; `photo_budget` is decremented by its photo
// count (INVALID_ARGUMENT once it would go negative, before allocating).
StatusOr<LawnMower> PlanLawnMower(const Polygon2d& roi, const LawnMowerSpec& spec,
                                  const Eigen::Vector2d& home_xy, const std::string& pass_name,
                                  const SurveyOptions& options, double& photo_budget) {
  const SweepFrame frame = SweepFrame::ForHeading(spec.heading_deg);
  double v_min = std::numeric_limits<double>::infinity(), v_max = -v_min;
  for (const Eigen::Vector2d& p : roi.vertices) {
    v_min = std::min(v_min, frame.V(p));
    v_max = std::max(v_max, frame.V(p));
  }
  // Lines spaced exactly line_spacing, centred on [v_min - margin, v_max + margin].
  const double span = v_max - v_min + 2.0 * spec.margin_across_m;
  const double num_lines = std::max(1.0, NumGaps(span, spec.line_spacing_m));
  if (num_lines > photo_budget) {
    return InvalidArgumentError(fmt::format(
        "the {} pass needs at least {} lines (one photo each), more than "
        "SurveyOptions::max_photos = {} allows; raise the altitude or GSD, lower the side "
        "overlap, or raise max_photos",
        pass_name, num_lines, options.max_photos));
  }
  const double v_first = 0.5 * (v_min + v_max) - 0.5 * (num_lines - 1.0) * spec.line_spacing_m;

  // Each line covers its strip (half a spacing either side), clamped to the
  // ROI so lines in the margin take the ROI's extent at its edge.
  std::vector<std::pair<double, std::vector<double>>> lines;  // (v, photo u ascending)
  for (int k = 0; k < static_cast<int>(num_lines); ++k) {
    const double v = v_first + k * spec.line_spacing_m;
    const double lo = std::clamp(v - 0.5 * spec.line_spacing_m, v_min, v_max);
    const double hi = std::clamp(v + 0.5 * spec.line_spacing_m, v_min, v_max);
    std::vector<LineInterval> pieces = StripExtent(roi, frame, lo, hi);
    for (LineInterval& piece : pieces) {
      piece.t_begin -= spec.margin_along_m;
      piece.t_end += spec.margin_along_m;
    }
    pieces = MergeIntervals(std::move(pieces));
    if (pieces.empty()) continue;
    double count = 0.0;
    for (const LineInterval& piece : pieces) {
      count += NumGaps(piece.t_end - piece.t_begin, spec.photo_spacing_m) + 1.0;
    }
    if (count > photo_budget) {
      return InvalidArgumentError(fmt::format(
          "the survey needs more than SurveyOptions::max_photos = {} photos (the {} pass alone "
          "reaches the limit at line {}); raise the altitude or GSD, lower the overlaps, or "
          "raise max_photos",
          options.max_photos, pass_name, k));
    }
    photo_budget -= count;
    lines.emplace_back(v, LinePhotoCoordinates(pieces, spec.photo_spacing_m));
  }

  if (lines.empty()) {  // a valid ROI meets every strip; see StripExtent
    return InternalError(
        fmt::format("the {} pass has no lines over a valid ROI (a bug)", pass_name));
  }

  // Of the four ways to fly the lines (first line at low or high v, first
  // direction +u or -u), start where the first photo is nearest home.
  struct Variant {
    bool reverse_lines;
    bool first_forward;
  };
  constexpr std::array<Variant, 4> kVariants = {Variant{false, true}, Variant{false, false},
                                                Variant{true, true}, Variant{true, false}};
  Variant best = kVariants[0];
  double best_distance = std::numeric_limits<double>::infinity();
  for (const Variant& variant : kVariants) {
    const auto& line = variant.reverse_lines ? lines.back() : lines.front();
    const double u = variant.first_forward ? line.second.front() : line.second.back();
    const double distance = (frame.Point(u, line.first) + spec.shift - home_xy).norm();
    if (distance < best_distance) {
      best_distance = distance;
      best = variant;
    }
  }
  if (best.reverse_lines) std::reverse(lines.begin(), lines.end());

  LawnMower result;
  bool forward = best.first_forward;
  for (const auto& [v, us] : lines) {
    LawnMowerLine line{.travel_heading_deg =
                           NormalizeDeg360(spec.heading_deg + (forward ? 0.0 : 180.0))};
    for (size_t i = 0; i < us.size(); ++i) {
      const double u = forward ? us[i] : us[us.size() - 1 - i];
      line.positions.push_back(frame.Point(u, v) + spec.shift);
    }
    result.num_photos += line.positions.size();
    result.lines.push_back(std::move(line));
    forward = !forward;
  }
  return result;
}

// Wraps capture waypoints into a flight: vertical climb over home to the
// survey height first, back over home at the end.
Flight MakeFlight(std::vector<Waypoint> captures, const Eigen::Vector3d& home, double flight_z,
                  double speed_mps) {
  Flight flight;
  if (captures.empty()) return flight;
  const Eigen::Vector3d over_home(home.x(), home.y(), flight_z);
  const bool needs_transit = (over_home - home).norm() > 1e-9;
  auto transit = [&](const Waypoint& like) {
    return Waypoint{.position_in_enu = over_home,
                    .yaw_deg = like.yaw_deg,
                    .gimbal_pitch_deg = like.gimbal_pitch_deg,
                    .capture = false,
                    .speed_mps = speed_mps,
                    .kind = "transit"};
  };
  if (needs_transit) flight.waypoints.push_back(transit(captures.front()));
  const Waypoint last = captures.back();
  for (Waypoint& w : captures) flight.waypoints.push_back(std::move(w));
  if (needs_transit) flight.waypoints.push_back(transit(last));
  return flight;
}

}  // namespace

ordered_json SurveyOptionsJson(const SurveyOptions& o) {
  return ordered_json{{"altitude_m", OptionalJson(o.altitude_m)},
                      {"gsd_m_per_px", OptionalJson(o.gsd_m_per_px)},
                      {"front_overlap", o.front_overlap},
                      {"side_overlap", o.side_overlap},
                      {"ground_height_m", o.ground_height_m},
                      {"speed_mps", o.speed_mps},
                      {"sweep_heading_deg", OptionalJson(o.sweep_heading_deg)},
                      {"margin_footprints", o.margin_footprints},
                      {"oblique", o.oblique},
                      {"oblique_pitch_deg", o.oblique_pitch_deg},
                      {"orbit", o.orbit},
                      {"orbit_radius_m", OptionalJson(o.orbit_radius_m)},
                      {"orbit_pitch_deg", OptionalJson(o.orbit_pitch_deg)},
                      {"min_altitude_m", o.min_altitude_m},
                      {"max_altitude_m", o.max_altitude_m},
                      {"max_photos", o.max_photos}};
}

StatusOr<SurveyOptions> SurveyOptionsFromJson(const ordered_json& json, const std::string& path,
                                              std::string_view source) {
  FieldReader r(json, path, source);
  r.RejectUnknown({"altitude_m", "gsd_m_per_px", "front_overlap", "side_overlap", "ground_height_m",
                   "speed_mps", "sweep_heading_deg", "margin_footprints", "oblique",
                   "oblique_pitch_deg", "orbit", "orbit_radius_m", "orbit_pitch_deg",
                   "min_altitude_m", "max_altitude_m", "max_photos"});
  auto flag = [&r](const char* key) {
    if (!r.Has(key)) r.Fail(r.Path(key), "is missing");
    return r.Bool(key, false);
  };
  SurveyOptions o;
  o.altitude_m = r.NumberOrNull("altitude_m");
  o.gsd_m_per_px = r.NumberOrNull("gsd_m_per_px");
  o.front_overlap = r.Number("front_overlap");
  o.side_overlap = r.Number("side_overlap");
  o.ground_height_m = r.Number("ground_height_m");
  o.speed_mps = r.Number("speed_mps");
  o.sweep_heading_deg = r.NumberOrNull("sweep_heading_deg");
  o.margin_footprints = r.Number("margin_footprints");
  o.oblique = flag("oblique");
  o.oblique_pitch_deg = r.Number("oblique_pitch_deg");
  o.orbit = flag("orbit");
  o.orbit_radius_m = r.NumberOrNull("orbit_radius_m");
  o.orbit_pitch_deg = r.NumberOrNull("orbit_pitch_deg");
  o.min_altitude_m = r.Number("min_altitude_m");
  o.max_altitude_m = r.Number("max_altitude_m");
  if (!r.Has("max_photos")) r.Fail(r.Path("max_photos"), "is missing");
  o.max_photos = r.Int("max_photos", 0);
  RETURN_IF_ERROR(r.status());
  RETURN_IF_ERROR(o.Check().WithContext(fmt::format("{}: {}", source, path)));
  return o;
}

namespace {

Status NotFinite(const char* field, double value) {
  return InvalidArgumentError(fmt::format("SurveyOptions::{} = {} must be finite", field, value));
}

}  // namespace

Status SurveyOptions::Check() const {
  if (altitude_m.has_value() == gsd_m_per_px.has_value()) {
    return InvalidArgumentError(
        fmt::format("SurveyOptions: exactly one of altitude_m and gsd_m_per_px must be set, {}",
                    altitude_m ? fmt::format("but both are (altitude_m = {}, gsd_m_per_px = {})",
                                             *altitude_m, *gsd_m_per_px)
                               : std::string("but neither is")));
  }
  if (altitude_m && !(*altitude_m > 0.0 && std::isfinite(*altitude_m))) {
    return InvalidArgumentError(fmt::format(
        "SurveyOptions::altitude_m = {} must be > 0 (metres above ground)", *altitude_m));
  }
  if (gsd_m_per_px && !(*gsd_m_per_px > 0.0 && std::isfinite(*gsd_m_per_px))) {
    return InvalidArgumentError(
        fmt::format("SurveyOptions::gsd_m_per_px = {} must be > 0 (metres per pixel, e.g. 0.01)",
                    *gsd_m_per_px));
  }
  for (const auto& [name, value] :
       {std::pair{"front_overlap", front_overlap}, std::pair{"side_overlap", side_overlap}}) {
    if (!(value > 0.0 && value < 1.0)) {
      return InvalidArgumentError(fmt::format(
          "SurveyOptions::{} = {} must be in (0, 1) (a fraction; 0.8 means 80 %)", name, value));
    }
  }
  if (!std::isfinite(ground_height_m)) return NotFinite("ground_height_m", ground_height_m);
  if (std::abs(ground_height_m) > 10000.0) {
    return InvalidArgumentError(
        fmt::format("SurveyOptions::ground_height_m = {} m is not a ground height (|h| <= 10 km)",
                    ground_height_m));
  }
  if (!(speed_mps > 0.0 && std::isfinite(speed_mps))) {
    return InvalidArgumentError(
        fmt::format("SurveyOptions::speed_mps = {} must be > 0 (metres per second)", speed_mps));
  }
  if (sweep_heading_deg && !std::isfinite(*sweep_heading_deg)) {
    return NotFinite("sweep_heading_deg", *sweep_heading_deg);
  }
  if (!(margin_footprints >= 0.0 && margin_footprints <= 2.0)) {
    return InvalidArgumentError(fmt::format(
        "SurveyOptions::margin_footprints = {} must be in [0, 2] (a fraction of the footprint)",
        margin_footprints));
  }
  if (!(oblique_pitch_deg >= -90.0 && oblique_pitch_deg <= -10.0)) {
    return InvalidArgumentError(fmt::format(
        "SurveyOptions::oblique_pitch_deg = {} must be in [-90, -10] (degrees below the "
        "horizon; -45 is usual)",
        oblique_pitch_deg));
  }
  if (orbit_radius_m && !(*orbit_radius_m > 0.0 && std::isfinite(*orbit_radius_m))) {
    return InvalidArgumentError(
        fmt::format("SurveyOptions::orbit_radius_m = {} must be > 0", *orbit_radius_m));
  }
  if (orbit_pitch_deg && !(*orbit_pitch_deg >= -90.0 && *orbit_pitch_deg <= 0.0)) {
    return InvalidArgumentError(
        fmt::format("SurveyOptions::orbit_pitch_deg = {} must be in [-90, 0]", *orbit_pitch_deg));
  }
  if (!(min_altitude_m >= 0.0 && std::isfinite(min_altitude_m))) {
    return InvalidArgumentError(
        fmt::format("SurveyOptions::min_altitude_m = {} must be >= 0", min_altitude_m));
  }
  if (!(max_altitude_m > min_altitude_m && std::isfinite(max_altitude_m))) {
    return InvalidArgumentError(
        fmt::format("SurveyOptions::max_altitude_m = {} must be finite and > min_altitude_m = {}",
                    max_altitude_m, min_altitude_m));
  }
  if (max_photos < 1) {
    return InvalidArgumentError(
        fmt::format("SurveyOptions::max_photos = {} must be >= 1", max_photos));
  }
  return OkStatus();
}

double MinimumWidthHeadingDeg(const Polygon2d& roi) {
  const Polygon2d hull = ConvexHull(roi);
  const size_t n = hull.size();
  if (n < 3) return 0.0;
  // The minimum width of a convex polygon is attained across one of its
  // edges (rotating calipers); O(n^2) here, ROIs are small.
  double best_width = std::numeric_limits<double>::infinity();
  double best_length = 0.0;
  Eigen::Vector2d best_direction = Eigen::Vector2d::UnitY();
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d& a = hull.vertices[i];
    const Eigen::Vector2d edge = hull.vertices[(i + 1) % n] - a;
    const double length = edge.norm();
    const Eigen::Vector2d direction = edge / length;
    double width = 0.0;
    for (const Eigen::Vector2d& p : hull.vertices) {
      const Eigen::Vector2d d = p - a;
      width = std::max(width, direction.x() * d.y() - direction.y() * d.x());
    }
    const double tolerance = 1e-9 * std::max(1.0, width);
    if (width < best_width - tolerance ||
        (std::abs(width - best_width) <= tolerance && length > best_length)) {
      best_width = width;
      best_length = length;
      best_direction = direction;
    }
  }
  double heading = std::atan2(best_direction.x(), best_direction.y()) / kDegToRad;
  heading = std::fmod(heading, 180.0);
  if (heading < 0.0) heading += 180.0;
  if (heading >= 180.0) heading -= 180.0;
  return heading;
}

StatusOr<Mission> PlanSurvey(const Polygon2d& roi, const Camera& camera,
                             const Eigen::Vector3d& home, const SurveyOptions& options) {
  RETURN_IF_ERROR(options.Check());
  RETURN_IF_ERROR(ValidateRoi(roi));
  RETURN_IF_ERROR(camera.Validate().WithContext("survey camera"));
  if (!home.allFinite() || home.cwiseAbs().maxCoeff() > kMaxMissionCoordinateM) {
    return InvalidArgumentError(fmt::format(
        "survey home ({}, {}, {}) is not finite or more than {:g} km from the local frame's "
        "origin",
        home.x(), home.y(), home.z(), kMaxMissionCoordinateM / 1000.0));
  }

  // Height from the GSD: GSD = distance / focal_px (nadir: distance = altitude).
  const double altitude_m =
      options.altitude_m ? *options.altitude_m : camera.DistanceForGsd(*options.gsd_m_per_px);
  const double gsd_m_per_px = camera.GsdAtDistance(altitude_m);
  if (altitude_m < options.min_altitude_m || altitude_m > options.max_altitude_m) {
    const std::string source =
        options.gsd_m_per_px
            ? fmt::format(
                  "SurveyOptions::gsd_m_per_px = {} needs an altitude of {:.3f} m with "
                  "this camera",
                  *options.gsd_m_per_px, altitude_m)
            : fmt::format("SurveyOptions::altitude_m = {}", altitude_m);
    return InvalidArgumentError(fmt::format(
        "{}, outside [min_altitude_m, max_altitude_m] = [{}, {}]; {}", source,
        options.min_altitude_m, options.max_altitude_m,
        altitude_m < options.min_altitude_m
            ? "ask for a coarser GSD or a higher altitude (the survey is safe only above every "
              "obstacle), or lower min_altitude_m"
            : "ask for a finer GSD or a lower altitude, or raise max_altitude_m if the airspace "
              "allows it"));
  }
  const double flight_z = options.ground_height_m + altitude_m;
  const double fx = camera.FocalLengthX(), fy = camera.FocalLengthY();
  // Image x (width) across track, image y (height) along track: see survey.h.
  const double footprint_across_m = altitude_m * camera.width / fx;
  const double footprint_along_m = altitude_m * camera.height / fy;
  const double line_spacing_m = footprint_across_m * (1.0 - options.side_overlap);
  const double photo_spacing_m = footprint_along_m * (1.0 - options.front_overlap);
  const double sweep_heading_deg =
      options.sweep_heading_deg
          ? std::fmod(std::fmod(*options.sweep_heading_deg, 180.0) + 180.0, 180.0)
          : MinimumWidthHeadingDeg(roi);
  const Eigen::Vector2d home_xy = home.head<2>();
  double photo_budget = options.max_photos;

  Mission mission{.home_in_enu = home, .camera = camera};

  // Nadir lawn-mower.
  ASSIGN_OR_RETURN(
      const LawnMower nadir,
      PlanLawnMower(roi,
                    LawnMowerSpec{.heading_deg = sweep_heading_deg,
                                  .line_spacing_m = line_spacing_m,
                                  .photo_spacing_m = photo_spacing_m,
                                  .margin_across_m = options.margin_footprints * footprint_across_m,
                                  .margin_along_m = options.margin_footprints * footprint_along_m},
                    home_xy, "nadir", options, photo_budget));
  {
    std::vector<Waypoint> captures;
    for (const LawnMowerLine& line : nadir.lines) {
      for (const Eigen::Vector2d& p : line.positions) {
        captures.push_back(Waypoint{.position_in_enu = {p.x(), p.y(), flight_z},
                                    .yaw_deg = line.travel_heading_deg,
                                    .gimbal_pitch_deg = -90.0,
                                    .capture = true,
                                    .speed_mps = options.speed_mps,
                                    .kind = "survey"});
      }
    }
    mission.flights.push_back(MakeFlight(std::move(captures), home, flight_z, options.speed_mps));
  }

  // Oblique passes: the camera looks along a fixed compass direction; the
  // lines run across it. Spacings from the footprint at the image centre,
  // where the slant distance is altitude / sin(depression):
  //
  //   drone *----------- offset = altitude / tan(depression)
  //          \ depression
  //           \  slant
  //   ground ---x------- look point on this pass's grid
  size_t num_oblique_photos = 0;
  if (options.oblique) {
    const double depression = -options.oblique_pitch_deg * kDegToRad;
    const double slant_m = altitude_m / std::sin(depression);
    const double across_image_m = slant_m * camera.width / fx;  // along the flight lines
    const double along_look_m = slant_m * camera.height / fy / std::sin(depression);
    const double offset_m = altitude_m * std::cos(depression) / std::sin(depression);
    for (const double look_yaw_deg : {0.0, 90.0, 180.0, 270.0}) {
      const Eigen::Vector2d look(std::sin(look_yaw_deg * kDegToRad),
                                 std::cos(look_yaw_deg * kDegToRad));
      ASSIGN_OR_RETURN(
          const LawnMower pass,
          PlanLawnMower(
              roi,
              LawnMowerSpec{.heading_deg = std::fmod(look_yaw_deg + 90.0, 180.0),
                            .line_spacing_m = along_look_m * (1.0 - options.side_overlap),
                            .photo_spacing_m = across_image_m * (1.0 - options.front_overlap),
                            .margin_across_m = options.margin_footprints * along_look_m,
                            .margin_along_m = options.margin_footprints * across_image_m,
                            .shift = -offset_m * look},
              home_xy, fmt::format("oblique {}", look_yaw_deg), options, photo_budget));
      std::vector<Waypoint> captures;
      for (const LawnMowerLine& line : pass.lines) {
        for (const Eigen::Vector2d& p : line.positions) {
          const Eigen::Vector2d target = p + offset_m * look;
          captures.push_back(Waypoint{
              .position_in_enu = {p.x(), p.y(), flight_z},
              .yaw_deg = look_yaw_deg,
              .gimbal_pitch_deg = options.oblique_pitch_deg,
              .capture = true,
              .speed_mps = options.speed_mps,
              .look_at_in_enu = Eigen::Vector3d(target.x(), target.y(), options.ground_height_m),
              .kind = "oblique"});
        }
      }
      num_oblique_photos += pass.num_photos;
      mission.flights.push_back(MakeFlight(std::move(captures), home, flight_z, options.speed_mps));
    }
  }

  // Orbit: counter-clockwise from the point nearest home, one photo every
  // horizontal FOV x (1 - front overlap) degrees of arc.
  size_t num_orbit_photos = 0;
  double orbit_radius_m = 0.0, orbit_pitch_deg = 0.0;
  if (options.orbit) {
    const Eigen::Vector2d center = Centroid(roi);
    if (options.orbit_radius_m) {
      orbit_radius_m = *options.orbit_radius_m;
    } else {
      for (const Eigen::Vector2d& p : roi.vertices) {
        orbit_radius_m = std::max(orbit_radius_m, (p - center).norm());
      }
    }
    orbit_pitch_deg = options.orbit_pitch_deg ? *options.orbit_pitch_deg
                                              : -std::atan2(altitude_m, orbit_radius_m) / kDegToRad;
    const double step_deg = camera.HorizontalFovRad() / kDegToRad * (1.0 - options.front_overlap);
    const int count = std::max(3, static_cast<int>(NumGaps(360.0, step_deg)));
    if (count > photo_budget) {
      return InvalidArgumentError(fmt::format(
          "the orbit's {} photos exceed what is left of SurveyOptions::max_photos = {}; lower "
          "the front overlap or raise max_photos",
          count, options.max_photos));
    }
    const Eigen::Vector2d to_home = home_xy - center;
    const double start_rad =
        to_home.squaredNorm() > 0.0 ? std::atan2(to_home.y(), to_home.x()) : 0.0;
    const double depression = -orbit_pitch_deg * kDegToRad;
    std::vector<Waypoint> captures;
    for (int k = 0; k < count; ++k) {
      const double angle = start_rad + 2.0 * std::numbers::pi * k / count;
      const Eigen::Vector2d radial(std::cos(angle), std::sin(angle));
      const Eigen::Vector2d p = center + orbit_radius_m * radial;
      const double yaw_deg =
          YawPitchFromDirection(Eigen::Vector3d(-radial.x(), -radial.y(), 0.0)).yaw_deg;
      std::optional<Eigen::Vector3d> look_at;
      if (depression > 0.0) {
        const Eigen::Vector2d target =
            p - radial * (altitude_m * std::cos(depression) / std::sin(depression));
        look_at = Eigen::Vector3d(target.x(), target.y(), options.ground_height_m);
      }
      captures.push_back(Waypoint{.position_in_enu = {p.x(), p.y(), flight_z},
                                  .yaw_deg = yaw_deg,
                                  .gimbal_pitch_deg = orbit_pitch_deg,
                                  .capture = true,
                                  .speed_mps = options.speed_mps,
                                  .look_at_in_enu = look_at,
                                  .kind = "orbit"});
    }
    num_orbit_photos = captures.size();
    mission.flights.push_back(MakeFlight(std::move(captures), home, flight_z, options.speed_mps));
  }

  ordered_json roi_json = ordered_json::array();
  for (const Eigen::Vector2d& p : roi.vertices) roi_json.push_back({p.x(), p.y()});
  ordered_json survey{{"altitude_m", altitude_m},
                      {"flight_height_m", flight_z},
                      {"gsd_m_per_px", gsd_m_per_px},
                      {"footprint_across_m", footprint_across_m},
                      {"footprint_along_m", footprint_along_m},
                      {"along_track_image_axis", "y (image height)"},
                      {"line_spacing_m", line_spacing_m},
                      {"photo_spacing_m", photo_spacing_m},
                      {"sweep_heading_deg", sweep_heading_deg},
                      {"num_lines", nadir.lines.size()},
                      {"num_nadir_photos", nadir.num_photos},
                      {"num_oblique_photos", num_oblique_photos},
                      {"num_orbit_photos", num_orbit_photos}};
  if (options.orbit) {
    survey["orbit_radius_m"] = orbit_radius_m;
    survey["orbit_pitch_deg"] = orbit_pitch_deg;
  }
  survey["num_photos"] = mission.NumCaptures();
  survey["num_flights"] = mission.flights.size();
  survey["path_length_m"] = mission.PathLengthM();
  mission.metadata = ordered_json{
      {"generator", "scanplan survey"},
      {"safety",
       "safe only if the altitude is above every obstacle in and around the ROI: all legs are "
       "horizontal at flight_height_m except the vertical climb and descent over home; "
       "clearance is not checked here"},
      {"options", SurveyOptionsJson(options)},
      {"roi", roi_json},
      {"survey", survey}};
  if (const Status valid = mission.Validate(); !valid.ok()) {
    return InternalError("the planned survey is invalid (a bug): " + valid.message());
  }
  return mission;
}

}  // namespace scanplan
