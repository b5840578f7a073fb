#pragma once

// The preview mesh and the known free space of a sparse model (DESIGN.md,
// step 2): Debian's COLMAP is built without CGAL, so `colmap
// delaunay_mesher` is not available and this replaces it.
//
// Method: Labatut, Pons, Keriven 2009, "Robust and efficient surface
// reconstruction from range data" (Computer Graphics Forum 28(8)), as
// simplified by Jancosek & Pajdla 2011, "Multi-view reconstruction
// preserving weakly-supported surfaces" (CVPR):
//
//  1. CGAL 3D Delaunay triangulation (Epick kernel, spatially sorted
//     insertion: deterministic) of the sparse points AND the camera centres.
//     The cameras are vertices so that the space between them and the scene
//     lies inside the triangulation and can be labelled free; triangles that
//     touch a camera vertex are never part of the surface.
//  2. Every observation (camera c sees point p) is a ray c -> p, walked
//     through the tetrahedra (CGAL's segment traverser, from p to c).
//     With w = visibility_weight:
//       - each facet the ray crosses gets capacity w from the cell on the
//         camera side to the cell on the point side (cutting it, i.e. camera
//         side free and point side occupied, contradicts the ray);
//       - the cell the ray leaves the camera in gets a source (free) link w;
//       - the cell containing p + sigma * (p - c) / |p - c|, just behind p
//         (sigma = sink_distance_factor * distance from p to its nearest
//         Delaunay neighbour point), gets a sink (occupied) link w.
//     Two terms beyond the rays (choices of this implementation):
//       - smoothness: every facet whose three vertices are points gets
//         smoothness_weight * area / (mean squared nearest-neighbour spacing
//         of its vertices), both ways; a minimal-surface regulariser in
//         place of Labatut's surface-quality term. Area weighting keeps the
//         inside of a closed object occupied (its facets span the object and
//         are large against the spacing; surface facets are small) and lets
//         cells no ray reached join their neighbours. Facets touching a
//         camera or the infinite vertex get none: they can never be surface.
//       - unseen: every finite cell no ray crossed gets a sink link
//         unseen_weight (space nobody saw through is presumed occupied;
//         only the cells just behind points get ray sink links, too few to
//         hold the inside of an object alone).
//     Infinite cells (outside the convex hull of points AND cameras) are
//     fixed occupied (sink link 1e9), unlike Labatut's free outside: with
//     the cameras inside the triangulation no ray reaches them, and where
//     the hull is made of points it is the underside of ground seen from
//     above, whose surface must close against the outside. Ray counts are
//     integers, so the capacities, hence the cut, do not depend on the
//     thread count.
//  3. s-t minimum cut, Boost boykov_kolmogorov_max_flow (Boykov & Kolmogorov
//     2004) on a CSR graph of the cells. Free = cells in the source tree at
//     the end (reachable from the source in the residual graph), all others
//     occupied.
//  4. Surface = facets between a free and an occupied cell, oriented so the
//     normal points into the free cell (towards the cameras), without facets
//     touching a camera vertex; optionally without degenerate triangles and
//     edge-connected pieces smaller than min_component_triangles. Vertices
//     are the sparse points used, in input order, unmoved: sparse regions
//     give large triangles (nothing is resampled or smoothed).
//  5. Known free space = the free finite tetrahedra that at least one ray
//     crossed (free_space.h); free cells no ray crossed are not "known".
//     FreeSpace answers queries with its own grid, not CGAL: CGAL 5.5's
//     locate keeps its random generator on the stack (thread-safe), but the
//     file read back has no triangulation, and the answers must not change
//     across the round trip.
//
// Frames and units: everything in the model's world frame (local ENU
// metres). Thread safety: BuildPreviewMesh is reentrant (no shared state)
// and runs the ray walk on OpenMP threads; results are the same for any
// thread count.

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <vector>

#include "scanplan/geometry/mesh.h"
#include "scanplan/recon/free_space.h"
#include "scanplan/util/progress.h"
#include "scanplan/util/status.h"

namespace scanplan {

struct ColmapModel;

// Sparse points with the cameras that observe them.
struct PreviewMeshInput {
  std::vector<Eigen::Vector3d> points_in_world;
  std::vector<std::array<uint8_t, 3>> colors;  // empty or one RGB per point
  std::vector<Eigen::Vector3d> camera_centers_in_world;
  // Per point: indices into camera_centers_in_world of the cameras that see
  // it (repeats are counted once). Empty lists are allowed (no rays).
  std::vector<std::vector<uint32_t>> visibility;
};

// From a COLMAP model (io/colmap_model.h): one camera centre per image, in
// the model's image order (CameraCenter(image.cam_from_world)); each point's
// track -> its visibility (distinct images, ascending index), colour = rgb.
// Points observed by fewer than `min_track_length` distinct images, whose
// mean reprojection error exceeds `max_reprojection_error_px` (an error < 0,
// "not computed", is kept), or whose track names an absent image, are
// dropped; points keep the model's order. Two-view points are the usual
// outliers of a sparse model (on the block scene, all six points more than
// 1 m below the ground had tracks of 2), and one outlier far away swells
// the triangulation with huge false triangles, hence the defaults.
PreviewMeshInput PreviewMeshInputFromModel(const ColmapModel& model, int min_track_length = 3,
                                           double max_reprojection_error_px = 2.0);

struct PreviewMeshOptions {
  // Capacity one ray adds to each facet it crosses and to the source link of
  // its first cell and the sink link of the cell behind its point (alpha_vis
  // of Labatut 2009). > 0.
  double visibility_weight = 1.0;
  // Smoothness per facet of point vertices, in units of the area of a
  // square of the local spacing (see above), both ways. >= 0; keep it well
  // below visibility_weight so one ray's evidence is not smoothed away.
  double smoothness_weight = 0.1;
  // Sink link of every finite cell that no ray crossed: space nobody saw
  // through is presumed occupied (so the inside of a closed object, where
  // only the cells just behind the points get ray sink links, is occupied).
  // >= 0.
  double unseen_weight = 0.5;
  // sigma / (distance from the point to its nearest Delaunay neighbour
  // point): how far behind each point the sink link is placed. In (0, 10].
  double sink_distance_factor = 0.5;
  // Surface pieces (connected across shared edges) with fewer triangles are
  // dropped. 0 or 1 = keep all. >= 0.
  int min_component_triangles = 0;
  // Drop triangles of zero area (collinear vertices).
  bool drop_degenerate_triangles = true;

  // OK, or INVALID_ARGUMENT naming "PreviewMeshOptions::field = value" and
  // the rule it breaks.
  Status Check() const;
};

struct PreviewMeshResult {
  // The surface; positions = points_in_world of the points used (input
  // order), colours from input.colors when given (else none), no normals.
  TriangleMesh mesh;
  FreeSpace free_space;  // the free finite tetrahedra rays crossed
  // For each mesh vertex, its index in input.points_in_world.
  std::vector<int> mesh_vertex_point_indices;
  int num_points = 0;           // points inserted (distinct positions)
  int num_tetrahedra = 0;       // finite tetrahedra of the triangulation
  int num_free_tetrahedra = 0;  // = free_space.num_tetrahedra()
  int num_rays = 0;             // observations walked
  double hull_volume_m3 = 0.0;  // volume of the convex hull of points and cameras
  double seconds_delaunay = 0, seconds_rays = 0, seconds_cut = 0;  // wall time per step
};

// Builds the preview mesh and free space of `input` (see the file comment).
// Errors (INVALID_ARGUMENT, naming the field or point index and a hint):
// options.Check(); fewer than 4 points; all points coplanar; colours or
// visibility sized differently from the points; a visibility index outside
// the cameras; a non-finite point or camera. CANCELLED when `progress`
// returns false (stages "delaunay", "visibility rays", "min cut",
// "surface"). INTERNAL when CGAL throws. An empty surface (no rays, or
// nothing carved) is not an error: an empty mesh and a warning (util/log.h).
// Time O(n log n + rays x cells per ray); memory about 1 KB per point.
StatusOr<PreviewMeshResult> BuildPreviewMesh(const PreviewMeshInput& input,
                                             const PreviewMeshOptions& options = {},
                                             const ProgressCallback& progress = nullptr);

}  // namespace scanplan
