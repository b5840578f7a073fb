#pragma once

// SIFT matching guided by known camera poses: a feature of image A is
// compared only with the features of image B that lie within
// max_epipolar_px of the epipolar line A's pose predicts, instead of all of
// them (COLMAP's CPU matcher compares every pair of descriptors).
//
// Why by hand: about 90 % of COLMAP's matching time is the brute-force
// descriptor comparison (reference/colmap.md: 0.13 CPU-s per pair at 1.5k
// features), and it has no CPU matcher that uses known poses (its
// guided_matching option only re-matches after geometric verification, on
// the GPU path). With the poses the scan loop knows (the simulator's truth;
// RTK on a real site) almost every candidate is ruled out by one dot
// product. colmap.md measured such a matcher about 30x faster than COLMAP's
// on the same pairs with the same quality. The matches then go through
// COLMAP's own geometric verification (`matches_importer --match_type raw`),
// so what reaches the triangulator is verified as before.
//
// The tests mirror COLMAP's SiftMatchingOptions: a descriptor distance is
// the angle between the two (L2-normalised, stored as bytes of norm ~512)
// descriptors, radians; the best must be below max_distance and below
// max_ratio times the second best; with cross_check, A's best in B must
// have A's feature as its own best in A.
//
// Frames: poses are COLMAP's cam_from_world; keypoints are full-size pixels
// (COLMAP's convention), undistorted through the camera model before the
// epipolar test, so the test holds for the distorted models too.
// Thread safety: pure functions.

#include <cstdint>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "scanplan/geometry/camera.h"
#include "scanplan/geometry/transform.h"
#include "scanplan/recon/colmap_database.h"
#include "scanplan/util/status.h"

namespace scanplan {

struct GuidedMatchingOptions {
  // Largest distance of a match from its epipolar line, pixels (in both
  // images with cross_check), > 0. 4: known poses put true matches within
  // about 1 px (SIFT keypoints are sub-pixel), and a band of 8 px over a
  // 480 px image leaves about 2 % of the features as candidates.
  double max_epipolar_px = 4.0;
  // A match must lie in front of both cameras at a depth of at most this,
  // metres (> 0): the epipolar band holds look-alikes at every depth, and
  // COLMAP's verification cannot reject them (they fit the epipolar
  // geometry by construction). 200: the pair selection's range.
  double max_depth_m = 200.0;
  // COLMAP's SiftMatching.max_ratio: best / second-best distance, in (0, 1].
  // Stricter than COLMAP's 0.8: the second best is only the second best in
  // the band, so a look-alike elsewhere in the image no longer makes a match
  // ambiguous, and verification cannot catch a wrong match on the line. On
  // the castle survey (55 photos, 291 pairs) 0.8 gave 1.3 % of the points
  // farther than 20 cm from the truth, 0.6 gave 0.21 % (COLMAP's matcher:
  // 0.27 %) with 22,412 points (COLMAP's: 22,963). A lone candidate in the
  // band is held to max_ratio * max_distance.
  double max_ratio = 0.6;
  // COLMAP's SiftMatching.max_distance: the largest descriptor angle,
  // radians, in (0, pi].
  double max_distance = 0.7;
  // Keep only mutual best matches (COLMAP's SiftMatching.cross_check).
  bool cross_check = true;

  // OK, or INVALID_ARGUMENT naming "GuidedMatchingOptions::field = value".
  Status Check() const;
};

// One image of a pair: its features, camera and known pose.
struct GuidedImage {
  const ColmapFeatures* features = nullptr;
  Camera camera;
  Rigid3d cam_from_world;
};

// The matches of A and B as (feature of A, feature of B), ascending by A's
// feature. Cameras at the same centre (no baseline, no epipolar geometry)
// give no matches. A keypoint in a photo's last 6 rows, a descriptor with
// fewer than two non-zero bins or one with a 255 bin (COLMAP's unset
// descriptors, which differ from run to run; no real SIFT descriptor has a
// 255 bin) matches nothing. Deterministic.
std::vector<std::pair<int, int>> MatchGuided(const GuidedImage& a, const GuidedImage& b,
                                             const GuidedMatchingOptions& options = {});

// One pair's matches for WriteMatchesText.
struct PairMatches {
  std::string name1, name2;                  // image names as in the database
  std::vector<std::pair<int, int>> matches;  // feature indices of name1, name2
};

// COLMAP's text format of raw feature matches for `colmap matches_importer
// --match_type raw`: per pair a line "name1 name2", one line "i j" per
// match, then an empty line. Written atomically. Errors: a name with a
// space or line break (the format cannot hold it), or the write failing.
Status WriteMatchesText(const std::vector<PairMatches>& pairs, const std::filesystem::path& path);

}  // namespace scanplan
