#pragma once

// Choosing the views to fly from the camera-cone candidates
// (camera_cones.h).
//
// kThesis reproduces thesis section 2.3.3 (Feldsam 2019): "from these cones
// we choose at least two points ... the selection is random, since all of
// them are correct". Two random views can be nearly the same (no baseline to
// triangulate) or far apart (too different to match), and a view of one
// target that also sees its neighbours is not exploited.
//
// kCoverage (default) goes past it:
//  1. per target, the pair of its candidates whose directions from the
//     look-at form a triangulation angle within [min, max] (the band in
//     which SfM triangulates well and features still match), the pair
//     seeing most of the target's sample area in both views winning a tie;
//     without such a pair the pair closest to the band;
//  2. then a greedy pass over all candidates that adds the view with the
//     largest saturating coverage gain: a sample's area counts until
//     `saturation` chosen views see it (the submodular greedy of Plan3D,
//     Hepp et al. 2018, "Plan3D: Viewpoint and trajectory optimization for
//     aerial multi-view stereo reconstruction"), until the best gain falls
//     below min_gain_footprint_fraction of a photo's footprint.
//
// Samples: the targets' sample_positions, capped per target at
// max_samples_per_target (area-weighted), which bounds the cost; coverage
// figures are in m^2 of the targets' total sample area either way.
//
// A sample is SEEN by a view when it is in front of the camera and projects
// inside the image, its normal is within max_incidence_deg of the direction
// to the camera, the ground sample distance there (camera.GsdAtDistance of
// the range) is at most target_gsd_m_per_px * gsd_tolerance, and the segment
// from the camera to the sample (lifted by the ray caster's
// surface_epsilon_m() along its normal) misses the mesh. Frames: local ENU
// metres.

#include <cstdint>
#include <span>
#include <vector>

#include "scanplan/geometry/camera.h"
#include "scanplan/geometry/raycaster.h"
#include "scanplan/util/status.h"
#include "scanplan/viewpoints/camera_cones.h"

namespace scanplan {

enum class ViewSelectionMethod {
  // min_views_per_target random candidates per target (seeded), as the
  // thesis did; no coverage pass.
  kThesis,
  // Triangulation-angle pair per target, then greedy saturating coverage.
  kCoverage,
};

struct ViewSelectionOptions {
  ViewSelectionMethod method = ViewSelectionMethod::kCoverage;
  // Views chosen per target before the coverage pass (all its candidates
  // when it has fewer). SfM needs two to triangulate. >= 1, <= 1000.
  int min_views_per_target = 2;
  // kCoverage: the band of triangulation angles (between the directions
  // from the look-at to two views) the first pair of each target should
  // fall in, degrees. 0 <= min <= max <= 180.
  double min_triangulation_angle_deg = 10.0;
  double max_triangulation_angle_deg = 30.0;
  // Largest angle between a sample's normal and its direction to the
  // camera for the sample to count as seen, degrees, in (0, 90].
  double max_incidence_deg = 60.0;
  // Ground sample distance wanted, metres per pixel (the value the cones
  // were built with, CameraConeOptions::target_gsd_m_per_px). > 0, finite.
  double target_gsd_m_per_px = 0.01;
  // A sample counts as seen up to target_gsd_m_per_px * gsd_tolerance (the
  // cones put the look-at at exactly the target GSD; the rest of the image
  // is farther). >= 1, finite.
  double gsd_tolerance = 1.5;
  // kCoverage: a sample's area counts towards a view's gain until this many
  // chosen views see it. >= 1, <= 1000.
  int saturation = 2;
  // kCoverage: the greedy pass stops when the best remaining gain is below
  // this fraction of one photo's footprint at the target GSD (width x
  // height x target_gsd_m_per_px^2, m^2): a view is worth flying when it
  // adds a good part of a photo. (A fraction of the total area would stop
  // at once on a large scene, where no single photo adds 1 %.) 0 = until no
  // view adds anything. In [0, 1000].
  double min_gain_footprint_fraction = 0.05;
  // kThesis: seed of the random choice (scanplan::Random).
  uint64_t seed = 1;
  // Samples of one target used for scoring: a target with more is scored on
  // this many, taken by systematic area-weighted sampling along its sample
  // order (each taken sample stands for 1/max of the target's area), so the
  // visibility rays per candidate and target are bounded. 0 = all samples.
  // >= 0, <= 1,000,000.
  int max_samples_per_target = 32;

  // OK, or INVALID_ARGUMENT naming "ViewSelectionOptions::field = value"
  // and the rule it breaks.
  Status Check() const;
};

struct ViewSelectionResult {
  // Indices into the candidates, in the order they were chosen: the
  // per-target views target by target (ascending), then the coverage pass.
  std::vector<int> chosen;
  // Sample area seen by at least 2 chosen views (the multi-view coverage of
  // DESIGN.md, without its triangulation-angle test), m^2.
  double covered_area_m2 = 0.0;
  // Sample area seen by at least 1 chosen view, m^2.
  double single_view_area_m2 = 0.0;
  // Sum of all sample areas, m^2.
  double total_area_m2 = 0.0;
  // Chosen views whose candidate belongs to each target (size = targets).
  std::vector<int> views_per_target;
  // Angle between the first two views chosen for each target, seen from its
  // look-at, degrees; 0 for a target with fewer than 2 chosen views.
  std::vector<double> triangulation_angle_deg;
  // (candidate, sample) pairs found visible; the size of the sparse
  // visibility table.
  int64_t num_visible_pairs = 0;
};

// Chooses views among `candidates` (CameraCones output: candidates[i].target
// indexes `targets`) by options.method; see the file comment. Visibility of
// every (capped, see max_samples_per_target) sample from every candidate is
// computed once, in parallel over candidates (OpenMP), and stored sparsely;
// only targets whose samples can lie within the GSD range of a candidate
// are tested (a KD-tree over the targets' sample balls finds them). Deterministic: the
// same inputs and options give the same result for any thread count (ties
// go to the lower candidate index).
// Degenerate input: no candidates give an empty choice; targets without
// samples get their per-target views and add nothing to the coverage pass.
// Errors (INVALID_ARGUMENT): options.Check(); an invalid camera; a candidate
// whose target is out of range or whose position is not finite
// ("candidate 7: ..."); a target whose sample arrays differ in size, or
// with a non-finite sample, a zero normal or a negative area ("target 2,
// sample 5: ...").
StatusOr<ViewSelectionResult> SelectViews(std::span<const CandidateView> candidates,
                                          std::span<const ViewTarget> targets, const Camera& camera,
                                          const RayCaster& mesh,
                                          const ViewSelectionOptions& options);

}  // namespace scanplan
