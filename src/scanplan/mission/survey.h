#pragma once

// The initial safe survey flight (thesis section 2.2, "Initial flight", and
// 1.1, "Orthographic photogrammetry"): before anything is known about the
// scene, the drone flies a lawn-mower (boustrophedon) pattern over the region
// of interest at a height that gives the requested ground sample distance,
// taking nadir photos with the requested front and side overlap; optionally
// four oblique passes (camera tilted, looking north, east, south and west, as
// the "one down, four at 45 degrees" aerial cameras of thesis 1.1) and an
// orbit around the ROI. Its photos give the first sparse model the rest of
// the pipeline improves.
//
// SAFETY. The survey is "safe" only because of its altitude: every segment
// of every flight is horizontal at ground_height_m + altitude, except the
// vertical climb and descent directly over home. Nothing here knows the
// scene, so the user must choose an altitude above every obstacle in and
// around the ROI (trees, masts, buildings) plus a margin; min_altitude_m and
// max_altitude_m only bound it. Clearance is checked later: the flight
// planner (flight zone, a later issue) against the reconstructed model, and
// the simulator's `fly` against the ground truth.
//
// Geometry. Frame: local ENU metres, z up; the ground is the plane
// z = ground_height_m. A nadir photo from height h covers the ground
// rectangle h * width / fx (image x) by h * height / fy (image y). The drone
// flies with its heading (yaw) along the flight line, so image x (the width,
// the long side of a landscape sensor) lies ACROSS track and image y (the
// height) ALONG track: the wide side sets the line spacing, which gives fewer
// lines and fewer turns.
//
//        across (left of the flight direction)
//          ^
//          |   line k+1  <----x-----x-----x-----x----   spacing = across footprint x (1 - side)
//          |   line k    ----x-----x-----x-----x---->   photos every along footprint x (1 - front)
//          +-----> along (the sweep heading)
//
// Lines are parallel to the sweep heading (by default the direction in which
// the ROI is narrowest, i.e. parallel to the convex-hull edge of minimum
// width, which needs the fewest lines). Line k is responsible for the strip
// of the ROI within half a line spacing of it and spans that strip's extent
// along the line (plus the margin), so every ROI point lies inside at least
// one nadir footprint, concave ROIs included: a line whose strip meets the
// ROI in several pieces is flown in pieces, with the photos of each piece,
// and crosses the gaps between them without photos.

#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>

#include "scanplan/geometry/camera.h"
#include "scanplan/geometry/polygon.h"
#include "scanplan/io/mission.h"
#include "scanplan/util/status.h"

namespace scanplan {

struct SurveyOptions {
  // Flight height above the ground plane, metres, > 0. Exactly one of
  // altitude_m and gsd_m_per_px must be set.
  std::optional<double> altitude_m;
  // Ground sample distance of the nadir photos, metres per pixel, > 0; the
  // altitude is then Camera::DistanceForGsd(gsd) (GSD = distance *
  // sensor_width / (focal * image_width) = distance / focal_px).
  std::optional<double> gsd_m_per_px;
  // Overlap of consecutive photos along a line, fraction in (0, 1); 0.8 is
  // the usual photogrammetry figure.
  double front_overlap = 0.8;
  // Overlap of neighbouring lines, fraction in (0, 1).
  double side_overlap = 0.7;
  // Height of the ground plane in ENU, metres (finite).
  double ground_height_m = 0.0;
  // Speed on every leg, metres per second, > 0.
  double speed_mps = 5.0;
  // Heading of the flight lines, degrees clockwise from north (finite; taken
  // modulo 180 since lines are flown both ways). Unset: the direction of
  // minimum ROI width (fewest lines), ties broken by the longer hull edge.
  std::optional<double> sweep_heading_deg;
  // How far the pattern reaches beyond the ROI, as a fraction of the
  // footprint, in [0, 2]: each line's ends extend by this times the
  // along-track footprint and the outermost lines by this times the
  // across-track footprint, so ROI edges get nearly the same overlap as its
  // middle. 0 puts the first and last photo centres of a line on the ROI
  // boundary.
  double margin_footprints = 0.5;
  // Add four oblique passes (camera looking north, east, south, west).
  bool oblique = false;
  // Gimbal pitch of the oblique passes, degrees, in [-90, -10] (0 = horizon).
  double oblique_pitch_deg = -45.0;
  // Add an orbit around the ROI centroid, camera aimed at it.
  bool orbit = false;
  // Orbit radius, metres, > 0. Unset: the largest distance from the ROI
  // centroid to a vertex (the circle encloses the ROI).
  std::optional<double> orbit_radius_m;
  // Orbit gimbal pitch, degrees, in [-90, 0]. Unset: aimed at the centroid
  // on the ground, -atan(altitude / radius).
  std::optional<double> orbit_pitch_deg;
  // Bounds on the altitude, metres above ground, 0 <= min < max. The
  // survey's safety relies on the altitude (see the file comment); max is
  // the usual legal limit for small drones (EU open category, US part 107).
  double min_altitude_m = 5.0;
  double max_altitude_m = 120.0;
  // Refuse to plan more photos than this (all passes), >= 1: a tiny GSD over
  // a large ROI would otherwise silently plan millions.
  int max_photos = 20000;

  // OK, or INVALID_ARGUMENT naming the first bad field as
  // "SurveyOptions::front_overlap = 1.2 must be in (0, 1)". Checks the
  // options alone; the camera-dependent checks (altitude from GSD within
  // [min, max]) are PlanSurvey's.
  Status Check() const;
};

// Plans the survey over `roi` (validated with ValidateRoi) for `camera`
// (validated), starting and ending at `home` (ENU metres).
//
// The mission has one flight per pass, in this order: the nadir
// lawn-mower; with `oblique` four oblique lawn-mowers, camera yaw fixed at
// 0, 90, 180, 270 degrees (north, east, south, west) and pitch
// oblique_pitch_deg, lines perpendicular to the viewing direction and
// shifted back by altitude / tan(-pitch) so the centre ray of each photo
// meets the ground on the nadir grid of that pass; with `orbit` a circle
// around the ROI centroid at the survey altitude, starting at the point
// nearest home and flown counter-clockwise, one photo every
// horizontal_fov * (1 - front_overlap) degrees. Each flight climbs
// vertically over home to the survey altitude first (a "transit" waypoint),
// flies its capture waypoints ("survey", "oblique", "orbit"), and ends over
// home before the vertical descent. Nadir capture waypoints have yaw along
// the flight line and gimbal pitch -90; the first line starts at the
// pattern corner nearest home.
//
// Oblique and orbit spacings use the footprint at the image centre (slant
// distance altitude / sin(-pitch)); along the oblique flight lines the image
// x axis is along track, so front_overlap applies to the image width there.
//
// Mission::metadata gets "generator", "options" (all fields), "roi", and
// "survey": altitude_m, flight_height_m (ENU z), gsd_m_per_px,
// footprint_across_m, footprint_along_m, line_spacing_m, photo_spacing_m,
// sweep_heading_deg, num_lines, num_nadir_photos, num_oblique_photos,
// num_orbit_photos, num_photos, path_length_m.
//
// Errors (INVALID_ARGUMENT): options.Check(), ValidateRoi, a bad camera or
// home, the altitude outside [min_altitude_m, max_altitude_m] (naming the
// GSD that led to it), more than max_photos photos. Deterministic: the same
// inputs give the same mission. Thread-safe (pure function).
StatusOr<Mission> PlanSurvey(const Polygon2d& roi, const Camera& camera,
                             const Eigen::Vector3d& home, const SurveyOptions& options);

// The default sweep heading for `roi`: degrees clockwise from north in
// [0, 180), parallel to the convex-hull edge across which the ROI is
// narrowest (ties: the longer edge, then the first). 0 for fewer than 3
// distinct vertices. Deterministic; thread-safe.
double MinimumWidthHeadingDeg(const Polygon2d& roi);

// Every field of `options` as JSON (unset optionals null): the survey
// mission's metadata, and the scan loop's record of what a work folder was
// started with.
nlohmann::ordered_json SurveyOptionsJson(const SurveyOptions& options);
// The inverse: the options of SurveyOptionsJson's form at JSON path `path`
// of `source` (messages). Errors (INVALID_ARGUMENT naming the field): a
// missing, unknown or mistyped field, and SurveyOptions::Check's.
StatusOr<SurveyOptions> SurveyOptionsFromJson(const nlohmann::ordered_json& json,
                                              const std::string& path, std::string_view source);

}  // namespace scanplan
