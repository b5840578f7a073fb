#pragma once

// A QGroundControl-like "Structure Scan": the capture a user would fly by
// hand around a building, and the baseline the automatic scan loop is
// measured against (together with the nadir survey, survey.h).
//
// QGC's pattern (QGroundControl, "Structure Scan" plan item): horizontal
// rings ("layers") around a polygon drawn around the structure, each at a
// fixed horizontal "scan distance" from it, the camera level (gimbal pitch
// 0) and looking at the structure, photos spaced along a ring by the front
// overlap, rings stacked from a bottom to a top height by the side overlap.
//
// Geometry. Frame: local ENU metres, z up. The footprint is taken as its
// convex hull H (counter-clockwise). A ring is the offset curve of H at
// distance d, the boundary of {p : dist(p, H) <= d}: every edge moved out by
// d along its outward normal, joined at each vertex by a circular arc of
// radius d around that vertex, whose angle is the vertex's exterior angle
// (the angles sum to 2 pi):
//
//          arc around v3     edge v3 -> v2 moved out by d
//             .----------------------------.
//            /  v3 +-----------------+ v2   \   (arcs of radius d)
//           |      |    footprint    |       |   d
//           |      |        H        |       |<---->
//            \  v0 +-----------------+ v1   /
//             '----------------------------'
//       start: the ring point nearest home; flown counter-clockwise
//
// so its length is perimeter(H) + 2 pi d, and every point of it is exactly
// d from H; its nearest point of H is the arc's vertex or the foot of the
// perpendicular on the edge, along the curve's inward normal. The drone
// flies straight segments between waypoints, which on an arc cut inside by
// the sag d (1 - cos(a / 2)) of a chord over angle a: extra non-capture
// waypoints split every arc so that the sag is at most kStructureScanMaxSag
// (0.5 %) of d, so the flown ring never comes closer than 0.995 d to H.
// Footprints of one or two distinct points are accepted (a mast gives a
// circle, a thin wall a stadium).
//
// Photos. A level photo at distance d from a surface facing it covers
// d * width / fx horizontally and d * height / fy vertically (image x is
// horizontal, roll 0). Photos are evenly spaced by arc length along the
// ring, at most horizontal * (1 - front_overlap) apart; rings are evenly
// spaced in height, at most vertical * (1 - side_overlap) apart.
//
// SAFETY. Like the survey, nothing here knows the scene. The rings are safe
// only if nothing outside the footprint polygon stands within d of it (in
// plan) between the bottom and top heights, and nothing inside the
// footprint reaches out beyond it (balconies, cranes, trees: draw the
// footprint around them); the transit legs are safe only if
// transit_height_m clears everything between home and the structure (use
// the survey's flight height). The vertical climbs and descents are at home
// and at the ring start, d from the footprint.

#include <Eigen/Core>
#include <optional>

#include "scanplan/geometry/camera.h"
#include "scanplan/geometry/mesh.h"
#include "scanplan/geometry/polygon.h"
#include "scanplan/io/mission.h"
#include "scanplan/util/status.h"

namespace scanplan {

// Largest sag of a flown chord on a ring's arcs, as a fraction of the scan
// distance: half the 1 % a ring may cut inside, so rounding never breaks it.
inline constexpr double kStructureScanMaxSag = 0.005;

// The structure's footprint: the 2D convex hull (ENU x, y; counter-clockwise,
// see ConvexHull) of the mesh vertices whose (x, y) lies inside `roi` and
// whose z is above ground_height_m + min_height_above_ground_m. With a mesh
// of the structure standing on a ground plane (or terrain lower than the
// threshold) this is the structure's outline; hills or trees inside the ROI
// above the threshold are included. Vertices only: a long triangle crossing
// the ROI boundary counts by its corners. May have 1 or 2 vertices (a pole,
// a wall seen edge-on); PlanStructureScan accepts those.
//
// Errors (INVALID_ARGUMENT): ValidateRoi(roi) fails; ground_height_m not
// finite; min_height_above_ground_m not finite or < 0; no vertex inside the
// ROI is above the threshold (the message gives how many vertices are
// inside and the highest z among them). Deterministic; thread-safe (pure).
StatusOr<Polygon2d> StructureFootprint(const TriangleMesh& mesh, const Polygon2d& roi,
                                       double ground_height_m, double min_height_above_ground_m);

struct StructureScanOptions {
  // Horizontal distance of the rings from the footprint, metres, > 0 (QGC's
  // "scan distance"). Exactly one of distance_m and gsd_m_per_px must be set.
  std::optional<double> distance_m;
  // Ground sample distance on a facade facing the camera, metres per pixel,
  // > 0; the distance is then Camera::DistanceForGsd(gsd).
  std::optional<double> gsd_m_per_px;
  // ENU z of the lowest ring, metres (finite). The default suits a
  // two-storey house on ground z = 0.
  double bottom_height_m = 3.0;
  // ENU z of the highest ring, metres, >= bottom_height_m (equal: one ring).
  double top_height_m = 12.0;
  // Overlap of consecutive photos along a ring, fraction in (0, 1) (QGC's
  // default 0.7).
  double front_overlap = 0.7;
  // Overlap of the photos of neighbouring rings, fraction in (0, 1).
  double side_overlap = 0.7;
  // When set, >= 1: the number of photos wanted; the overlaps are then
  // ignored and the horizontal and vertical spacings are chosen in the ratio
  // of the photo footprint (width : height), as small as possible while the
  // total stays <= target_photos, i.e. the total is as close to it as the
  // ring structure allows without exceeding it.
  std::optional<int> target_photos;
  // ENU z of the transit legs from home to the ring start and back, metres,
  // >= top_height_m and >= home's z: must clear everything on the way (give
  // the survey's flight height).
  double transit_height_m = 30.0;
  // Speed on every leg, metres per second, > 0.
  double speed_mps = 5.0;
  // Smallest scan distance accepted, metres, >= 0 (a GSD asking for less
  // is refused: too close to the walls to fly).
  double min_distance_m = 1.0;
  // Refuse to plan more photos than this, >= 1 (and >= target_photos).
  int max_photos = 20000;

  // OK, or INVALID_ARGUMENT naming the first bad field as
  // "StructureScanOptions::front_overlap = 1.2 must be in (0, 1)". Checks the
  // options alone; the camera- and home-dependent checks (distance from GSD
  // >= min_distance_m, transit above home) are PlanStructureScan's.
  Status Check() const;
};

// Plans the structure scan around `footprint` (its convex hull is used; any
// order, >= 1 distinct finite vertex) for `camera` (validated), starting and
// ending at `home` (ENU metres).
//
// One flight: a vertical climb over home to transit_height_m ("transit"),
// a horizontal leg to above the ring start (the ring point nearest home,
// "transit"), a vertical descent to the bottom ring, then each ring from
// bottom to top: flown counter-clockwise (seen from above) as a closed loop
// back to its start, capture waypoints ("structure", capture true) evenly
// spaced by arc length with the first at the start, non-capture
// "structure" waypoints splitting the arcs (and closing the loop), every
// ring waypoint with yaw facing its nearest footprint point (the inward
// normal of the ring), gimbal pitch 0 and, for captures, look_at = that
// footprint point at the ring's height; a vertical move at the start to the
// next ring; finally a vertical climb to transit height ("transit") and the
// leg back over home ("transit"), from where the flight descends to home.
// Transit waypoints over home are left out when home is already at
// transit height.
//
// Mission::metadata gets "generator": "structure_scan", "safety",
// "options" (all fields), "footprint" (the hull), and "structure_scan":
// distance_m, gsd_m_per_px, photo_footprint_horizontal_m,
// photo_footprint_vertical_m, ring_length_m, photos_per_ring,
// photo_spacing_m, num_rings, ring_spacing_m, ring_heights_m,
// front_overlap_achieved, side_overlap_achieved (1 - spacing / footprint;
// negative means gaps), num_photos, min_ring_distance_m (the closest the
// flown ring polyline comes to the hull), path_length_m.
//
// Errors (INVALID_ARGUMENT): options.Check(); an empty footprint or a
// non-finite vertex; a bad camera or non-finite home; the distance from the
// GSD below min_distance_m; transit_height_m below home; target_photos
// smaller than the number of rings that bottom to top needs (2 when
// bottom < top); more than max_photos photos. Deterministic: the same
// inputs give the same mission. Thread-safe (pure function).
StatusOr<Mission> PlanStructureScan(const Polygon2d& footprint, const Camera& camera,
                                    const Eigen::Vector3d& home,
                                    const StructureScanOptions& options);

}  // namespace scanplan
