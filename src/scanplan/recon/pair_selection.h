#pragma once

// Which image pairs to match, chosen from known or prior camera poses
// instead of all n (n - 1) / 2 pairs.
//
// Feature matching is COLMAP's slowest step (exhaustive: 110 s for 40
// images, 7 min for 80 on 2 cores; reference/colmap.md). With poses known
// (simulator truth, RTK, or a previous iteration's model) only pairs whose
// views can overlap are worth matching; they go to `colmap matches_importer
// --match_type pairs` through WriteImagePairs. This is the geometric
// counterpart of COLMAP's spatial matcher (which uses positions only):
// footprints are projected, so cameras that are close but look apart are not
// paired, and distant cameras that see the same ground are.
//
// Frames and units: poses are COLMAP's cam_from_world in the local ENU frame,
// metres, z up (DESIGN.md). Thread safety: pure functions; SelectImagePairs
// uses all OpenMP threads and gives the same result for any thread count.

#include <filesystem>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "scanplan/geometry/camera.h"
#include "scanplan/geometry/raycaster.h"
#include "scanplan/geometry/transform.h"
#include "scanplan/util/status.h"

namespace scanplan {

// One image: its intrinsics and pose.
struct PairView {
  Camera camera;
  Rigid3d cam_from_world;
};

struct PairSelectionOptions {
  // Each image is always paired with its k nearest camera centres (3D
  // Euclidean; all centres tied with the k-th are included), whatever their
  // footprints: a safety net that keeps the match graph connected where the
  // surface proxy is wrong (a camera looking at the horizon, a missed
  // building). >= 0; 0 = footprints only. 4: the nearest photos along and
  // across the lines of a lawn-mower, at most 4 n extra pairs (more
  // with ties), and usually pairs the footprint test already chose.
  int num_nearest_neighbors = 4;
  // A pair is chosen when BOTH overlap(i -> j) and overlap(j -> i) reach
  // this: the fraction of an image's footprint samples that the other image
  // sees (see SelectImagePairs). Taking the smaller direction approximates
  // the number of shared features, which the smaller shared image area
  // bounds. In (0, 1]. 0.3 keeps, for a 75 % front / 60 % side nadir
  // survey, the neighbours one and two photos along the line (0.75, 0.5),
  // on the next line (0.6) and diagonally (0.45; 0.3 for two along and one
  // across is on the edge), about 10-14 per image, and nadir-oblique pairs
  // whose shared ground fills a third of the oblique view; it drops the
  // weak ones (three along: 0.25, two lines apart: 0.2) whose matches add
  // little but time. On the 80-image survey + oblique set of the cost note
  // below, 0.3 (with k = 4 and 50 degrees) chooses 626 of 3,160 pairs
  // (reference/colmap.md matched 607 of 3,160 overlapping pairs for its own
  // 80-image set, as many 3D points as exhaustive matching); 0.25 gives
  // 703, 0.35 gives 486.
  double min_overlap = 0.3;
  // A footprint sample counts as seen by the other image only when the two
  // rays to it (from each camera centre) meet at no more than this angle,
  // degrees, in (0, 180]. SIFT matching degrades fast beyond ~40-50 degrees
  // of viewpoint change: 50 keeps nadir-oblique pairs of a 45 degree oblique
  // survey and same-direction obliques, and drops opposite obliques (~90
  // degrees) and neighbouring directions (~60), which rarely match.
  double max_viewing_angle_deg = 50.0;
  // Footprint samples: a grid of samples_per_axis x samples_per_axis pixel
  // rays per image (at the centres of equal cells), in [2, 1024]. 16 (256 samples)
  // resolves overlap to ~1/16 per image axis, finer than min_overlap needs.
  int samples_per_axis = 16;
  // With no surface given, rays hit the plane z = ground_height_m (ENU
  // metres, finite) instead.
  double ground_height_m = 0;
  // A ray that hits nothing within this distance from its camera (metres
  // along the ray, > 0) gives no sample, and a sample farther than this from
  // the other camera is not seen by it. 200 m: beyond the 170 m slant range
  // of a 45 degree oblique at the 120 m legal ceiling; far ground (near the
  // horizon) is too coarse to match.
  double max_depth_m = 200.0;
  // With a surface, a sample counts as seen by the other image only when
  // the segment from that camera to it misses the surface (occlusion).
  // Without a surface (ground plane) nothing occludes.
  bool check_occlusion = true;

  // OK, or INVALID_ARGUMENT "PairSelectionOptions::field = value ..." naming
  // the first bad field and the rule it breaks.
  Status Check() const;
};

// The image pairs (i, j), i < j, indices into `views`, worth matching.
//
// Footprints: for each image, the rays through a grid of pixels
// (samples_per_axis per axis, cell centres; undistorted with the camera
// model) are cast into the world and intersected with `surface` (e.g. the
// previous iteration's preview mesh, in ENU metres) when given, else with the
// plane z = ground_height_m; rays that hit nothing within max_depth_m give no
// sample. overlap(i -> j) = the fraction of i's samples p that j sees: p
// projects inside image j with positive depth, |p - centre_j| <=
// max_depth_m, the angle at p between the rays from both centres is at most
// max_viewing_angle_deg, and (with a surface and check_occlusion) the
// segment centre_j -> p is clear of the surface. Occlusion of i's own rays
// is what the first hit already gives. An image with no samples (looking at
// the sky) has overlap 0 with every image.
//
// A pair is chosen when min(overlap(i -> j), overlap(j -> i)) >= min_overlap,
// or j is among i's num_nearest_neighbors nearest camera centres (or i among
// j's), ties at the k-th distance included (nanoflann KD-tree).
//
// Result: sorted lexicographically, no duplicates, deterministic (for any
// thread count). Fewer than 2 views give an empty list (not an error).
// Cost: O(n^2 samples) projections (pairs whose footprint samples all lie
// beyond max_depth_m of the other camera are skipped without projecting).
// Measured with the defaults on 2 cores, sim640 survey at 30 m, 75 % / 60 %
// overlap plus four 45 degree oblique passes: 80 views 30 ms (626 of 3,160
// pairs chosen, one connected match graph), 723 views 1.1 s (7,563 of
// 261,003 pairs).
// Errors (INVALID_ARGUMENT): options.Check(); a view whose camera fails
// Camera::Validate() or whose pose is non-finite or has a zero quaternion,
// naming the view index.
StatusOr<std::vector<std::pair<int, int>>> SelectImagePairs(
    std::span<const PairView> views, const PairSelectionOptions& options = {},
    const RayCaster* surface = nullptr);

// The name checks of WriteImagePairs for pair number `pair` of the file at
// `path` (also used by the raw matches file of recon/guided_matching.h).
Status CheckImagePairNames(const std::string& name1, const std::string& name2,
                           const std::filesystem::path& path, size_t pair);

// Writes COLMAP's pairs file for `colmap matches_importer --match_type
// pairs`: one "name_i name_j" line per pair, in the given order, names
// relative to the image folder (as in COLMAP's database). Written atomically
// (io/file_util.h), so a reader sees the old file or the whole new one; an
// empty list gives an empty file.
// Errors: INVALID_ARGUMENT naming the pair index when a name is empty,
// holds whitespace or a control character (COLMAP splits lines on spaces),
// starts with '#' (a comment line to COLMAP), or both names are equal;
// FAILED_PRECONDITION naming the path when it cannot be written.
Status WriteImagePairs(std::span<const std::pair<std::string, std::string>> pairs,
                       const std::filesystem::path& path);

}  // namespace scanplan
