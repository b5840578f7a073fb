#pragma once

// Insufficient detail (thesis 2.3.1): which parts of a preview mesh need new
// photos.
//
// A preview mesh from a sparse SfM model has small triangles where many
// features were matched and large ones where there were few. The thesis
// flags every triangle with an edge longer than a threshold (its Figure 2.9
// uses 1 m) as "insufficient detail" and subdivides it, so that a flagged
// triangle larger than a camera's footprint becomes several targets.
//
// A large triangle has one of two causes the size alone cannot tell apart:
// the surface was not photographed well enough (re-shoot it), or it was
// photographed well and has no texture, so no features can ever be matched
// on it (re-shooting does not help). The thesis proposes, but does not
// build, a test for the second case; it is built here: a flagged triangle
// that at least `min_good_views` existing images see unoccluded, inside the
// image, at or below the target GSD and within the incidence limit is
// classed textureless and is not a target.
//
//   input triangle  --edge > max_edge_length_m?--no-->  kDetailed (kept as is)
//                                |yes (or target_all)
//                   midpoint subdivision 1 -> 4, repeated until every
//                   edge <= max_subdivided_edge_m
//                                |
//                   per sub-triangle: good views >= min_good_views?
//                         |yes (and !target_all)        |no
//                      kTextureless                  kDeficient  -> targets.h
//
// The edge test says where the model lacks detail, not whether the photos
// can give it: a preview has small triangles wherever features matched,
// which the survey's far, steep photos achieve on roofs and on wall tops
// seen at a slant. The optional multi-view test (require_covered, not in
// the thesis) also flags a kDetailed triangle that the images so far do not
// cover the way eval/coverage.h measures: two good views (GSD relaxed by
// covered_gsd_tolerance) of which some pair is min_triangulation_angle_deg
// or more apart at the centroid. It uses only the known poses and the
// preview, so it works on a real site as well as in the simulator.
//
// Frames and units: the mesh and the cameras share one metric frame (local
// ENU metres, z up); poses follow COLMAP (cam_from_world, camera looks
// along +z).
//
// Thread safety: FindDeficientSurface is reentrant; it runs the per-triangle
// visibility test on all OpenMP threads and gives the same result for any
// thread count.

#include <array>
#include <cstdint>
#include <span>
#include <string_view>
#include <vector>

#include "scanplan/geometry/camera.h"
#include "scanplan/geometry/mesh.h"
#include "scanplan/geometry/raycaster.h"
#include "scanplan/geometry/transform.h"
#include "scanplan/util/status.h"

namespace scanplan {

// What a triangle of the analysed mesh needs.
enum class SurfaceClass : uint8_t {
  kDetailed = 0,     // small enough: the model has detail there; no new photos
  kDeficient = 1,    // too little detail and not yet photographed well: a target
  kTextureless = 2,  // too little detail although photographed well: not re-shot
};

// "detailed", "deficient", "textureless"; "unknown" for other values.
std::string_view SurfaceClassName(SurfaceClass c);

// An image flown so far: its intrinsics and pose (COLMAP convention).
struct ObservingCamera {
  Camera camera;
  Rigid3d cam_from_world;
};

struct DeficiencyOptions {
  // A triangle with an edge longer than this has too little detail, metres,
  // finite and > 0. The thesis ties the threshold to the detail wanted and
  // filters its building-scale scans at 1 m (Figure 2.9), the default here.
  double max_edge_length_m = 1.0;
  // Full-coverage mode: every triangle is a target (kDeficient), whatever
  // its size and however well it was seen (the textureless test is not
  // applied; good_views is still reported).
  bool target_all = false;
  // Flagged triangles are split (edge midpoints, 1 -> 4, repeated) until no
  // edge is longer than this, metres, finite and > 0. The CLI sets it to a
  // fraction of the camera footprint at the target GSD; the default equals
  // the detail threshold, so targets are at most ~1 m apart, about the
  // spacing the clustering's eps is derived from (thesis 2.3.2).
  double max_subdivided_edge_m = 1.0;
  // Pixel size on the surface an existing image must reach to count as a
  // good view, metres per pixel, finite and > 0. 1 cm/px is a typical
  // building survey.
  double target_gsd_m_per_px = 0.01;
  // Largest angle between the triangle's normal and the direction from its
  // centroid to the camera for a good view, degrees, in (0, 90). 60 degrees
  // keeps the foreshortening of the surface at most 2x.
  double max_incidence_deg = 60.0;
  // Good views that make a flagged triangle textureless, >= 1. The thesis
  // asks for three: two images match a feature, a third confirms it.
  int min_good_views = 3;
  // The multi-view test (see the file comment): a kDetailed triangle
  // without a covering pair of good views becomes kDeficient. Ignored with
  // target_all (every triangle is a target anyway).
  bool require_covered = false;
  // A view counts for the multi-view test up to target_gsd_m_per_px x this,
  // >= 1, finite: the same 1.5 as CoverageOptions::gsd_tolerance, so the
  // test asks for what the loop measures.
  double covered_gsd_tolerance = 1.5;
  // Least angle between the directions to two good views for the pair to
  // cover, degrees, in [0, 90]: CoverageOptions::min_triangulation_angle_deg.
  double min_triangulation_angle_deg = 5.0;

  // OK, or INVALID_ARGUMENT naming "DeficiencyOptions::<field> = <value>"
  // and the rule it breaks.
  Status Check() const;
};

struct DeficiencyResult {
  // The input's non-degenerate triangles, in input order, each flagged one
  // replaced in place by its sub-triangles (same orientation). Vertices are
  // the input's, unchanged and in order, followed by the new edge midpoints
  // (shared between flagged neighbours; an unflagged neighbour keeps its
  // edge, so T-junctions can appear at the border of a flagged region).
  // Normals, uvs and colours of new vertices are interpolated; materials
  // and textures are copied; sub-triangles keep their source's material.
  TriangleMesh mesh;
  std::vector<SurfaceClass> classes;  // per triangle of `mesh`
  std::vector<int> source_triangle;   // per triangle of `mesh`: its index in the input
  // Per triangle of `mesh`: existing images that see it well (see
  // DeficiencyOptions::min_good_views). Triangles the edge test keeps are
  // only tested with require_covered; then this counts their views at the
  // multi-view test's relaxed GSD. Untested triangles have 0.
  std::vector<int> good_views;
  struct ClassTotal {
    int triangles = 0;   // triangles of `mesh` in the class
    double area_m2 = 0;  // their total area, square metres
  };
  std::array<ClassTotal, 3> totals;  // indexed by SurfaceClass
  // The kDeficient triangles that only the multi-view test flagged (part of
  // totals[kDeficient]); zero without require_covered.
  ClassTotal uncovered;
  // Input triangles skipped and left out of `mesh`: zero area (collinear or
  // repeated vertices, |cross| <= 1e-12 x longest edge^2) or a non-finite
  // vertex. Logged as one warning.
  int degenerate_ignored = 0;
};

// Classifies the surface of a preview mesh against the images flown so far
// (thesis 2.3.1; see the file comment).
//
// A good view of a flagged (sub-)triangle with centroid c and unit normal n
// (from its vertex order; counter-clockwise seen from outside, so cameras
// must be on that side) is a camera with centre C such that
//  - the angle between n and C - c is <= max_incidence_deg,
//  - c is in front of the camera and projects inside the image,
//  - Camera::GsdAtDistance(|C - c|) <= target_gsd_m_per_px (the pixel size
//    across the line of sight; slant is limited by the incidence test), and
//  - the segment from c + surface_epsilon_m() * n to C is clear of
//    `occluders` (RayCaster::SegmentClear).
// `occluders` is the surface that blocks lines of sight (usually a
// RayCaster over the same mesh; it may be a different, e.g. denser, one);
// nullptr builds one from the non-degenerate triangles of `mesh`. Without
// cameras every flagged triangle is kDeficient.
//
// With options.require_covered, a triangle the edge test keeps is
// kDeficient unless two of its good views (the same tests, with the GSD up
// to target_gsd_m_per_px x covered_gsd_tolerance) have directions from c at
// least min_triangulation_angle_deg apart.
//
// No flagged triangle is an ordinary outcome (all kDetailed, totals say so).
//
// Errors (INVALID_ARGUMENT unless said otherwise):
// - options.Check()'s error;
// - "has no triangles" for a mesh without triangles;
// - a triangle with a vertex index out of range (names the triangle);
// - a camera that fails Camera::Validate() or a non-finite pose (names the
//   camera index);
// - subdivision that would give more than 2^26 triangles (names
//   max_subdivided_edge_m; hint: raise it);
// - RayCaster::Build's error when occluders == nullptr.
StatusOr<DeficiencyResult> FindDeficientSurface(const TriangleMesh& mesh,
                                                std::span<const ObservingCamera> cameras,
                                                const DeficiencyOptions& options = {},
                                                const RayCaster* occluders = nullptr);

}  // namespace scanplan
