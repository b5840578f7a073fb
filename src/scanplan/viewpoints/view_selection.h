#pragma once

// Choosing the views to fly from the camera-cone candidates
// (camera_cones.h).
//
// kThesis reproduces thesis section 2.3.3 (Feldsam 2019): "from these cones
// we choose at least two points ... the selection is random, since all of
// them are correct". Two random views can be nearly the same (no baseline to
// triangulate) or far apart, and a view of one target that also sees its
// neighbours is not exploited, so the photo count grows with the number of
// targets, not with the area.
//
// kCoverage (default) is one selection over the candidates of all targets,
// scored on the coverage the evaluation measures (eval/coverage.h): a sample
// is COVERED when two views SEE it (below) from directions at least
// min_triangulation_angle_deg apart. The objective is
//
//   f(S) = sum over samples of area x level / 2,
//   level = 0 (no view of S sees it), 1 (seen, not covered), 2 (covered),
//
// so a first view earns half of a sample's area and the view that covers it
// the other half. Photos already taken (SelectionContext::existing) count in
// f and cost nothing. Each view costs the seconds it adds to a flight:
// service_time_s (hover and photo) plus the rest-to-rest time from the
// nearest chosen view or the start (the flight-time model's trapezoid,
// flight/flight_time.h), the travel estimate of a nearest-neighbour tour.
// Plan3D (Hepp et al. 2018) maximises coverage under a travel budget; here
// the budget is spent where it buys most area per second. The rate
//
//   rate_min = min_gain_footprint_fraction x footprint / service_time_s
//
// (footprint = width x height x target GSD^2, m^2) is the least area per
// second a view must be worth, and the three passes all improve
// J(S) = f(S) - rate_min x cost(S):
//  1. greedy: the candidate of largest gain per second, evaluated lazily
//     (Minoux 1978; stale gains are re-evaluated at the top of the heap),
//     while that rate is at least rate_min;
//  2. removal: the chosen view of least loss per second (what f loses
//     without it, over its cost), while below rate_min; a view the others
//     make redundant loses 0, so every such view goes;
//  3. swaps: each chosen view in turn is replaced by the candidate, among
//     those that see most of what only it gives, that raises J most, and
//     the removal pass then runs among the views that share samples with
//     the new one (a 2-for-1 swap); for max_swap_passes passes or until
//     swap_time_limit_s.
// f is not submodular (a view that adds no pair now may pair with a later
// one), so the lazy greedy is a heuristic, not Nemhauser's (1 - 1/e); the
// removal and swap passes repair what it misses. Where every pair of views
// of a sample is far enough apart, f is a saturating coverage (submodular)
// and the greedy's count is within H(max gain) of the optimum (Wolsey 1982).
//
// Samples: the targets' sample_positions, capped per target at
// max_samples_per_target (area-weighted), which bounds the cost; coverage
// figures are in m^2 of the targets' total sample area either way, without
// the samples that are orientation hypotheses (scored, not reported).
//
// A sample is SEEN by a view when it is in front of the camera and projects
// inside the image (less image_margin), its normal is within max_incidence_deg of the direction
// to the camera, the ground sample distance there (camera.GsdAtDistance of
// the range) is at most target_gsd_m_per_px * gsd_tolerance, and the segment
// from the camera to the sample (lifted by the ray caster's
// surface_epsilon_m() along its normal) misses the mesh: the tests of
// eval/coverage.h. Frames: local ENU metres.

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "scanplan/analysis/deficiency.h"
#include "scanplan/geometry/camera.h"
#include "scanplan/geometry/raycaster.h"
#include "scanplan/util/status.h"
#include "scanplan/viewpoints/camera_cones.h"

namespace scanplan {

enum class ViewSelectionMethod {
  // min_views_per_target random candidates per target (seeded), as the
  // thesis did; no coverage pass.
  kThesis,
  // One global selection: greedy by gain per second, removal, swaps.
  kCoverage,
};

struct ViewSelectionOptions {
  ViewSelectionMethod method = ViewSelectionMethod::kCoverage;
  // kThesis: views chosen per target (all its candidates when it has
  // fewer). SfM needs two to triangulate. >= 1, <= 1000.
  int min_views_per_target = 2;
  // Least angle between the directions from a sample to two views for the
  // pair to cover it, degrees, in [0, 90]: CoverageOptions'
  // min_triangulation_angle_deg, so the selection scores what the loop
  // measures.
  double min_triangulation_angle_deg = 5.0;
  // A line of sight ignores its last this-many metres before the sample
  // (0: the whole segment to the sample lifted by the ray caster's
  // surface_epsilon_m()). Set to about a splat's size for a point cloud's
  // splat mesh, whose neighbouring splats on a curved surface would
  // otherwise hide each sample from its own views. >= 0, finite.
  double line_of_sight_tolerance_m = 0.0;
  // kCoverage: views a sample needs to count as covered, among them a pair
  // the triangulation angle apart, >= 2, <= 100. 2 is the evaluation's
  // definition; more buys a margin against a preview that is not the
  // truth (a wall's true normal, an occluder the preview lacks).
  int views_per_sample = 2;
  // Largest angle between a sample's normal and its direction to the
  // camera for the sample to count as seen, degrees, in (0, 90]. The
  // evaluation's 60 less a margin: the views are planned on a preview,
  // whose normals and positions are not the truth's.
  double max_incidence_deg = 55.0;
  // Ground sample distance wanted, metres per pixel (the value the cones
  // were built with, CameraConeOptions::target_gsd_m_per_px). > 0, finite.
  double target_gsd_m_per_px = 0.01;
  // A sample counts as seen up to target_gsd_m_per_px * gsd_tolerance: the
  // evaluation's 1.5 less a margin, as above. >= 1, finite.
  double gsd_tolerance = 1.4;
  // And only inside the image less this fraction of its width and height
  // on every side: the samples stand for the surface around them, which
  // the frame's edge may cut, and matching is weakest at the border. In
  // [0, 0.5).
  double image_margin = 0.05;
  // kCoverage: the least worth of a view, as a fraction of one photo's
  // footprint at the target GSD per service_time_s (rate_min of the file
  // comment). 0 = every view that adds anything. In [0, 1000].
  double min_gain_footprint_fraction = 0.005;
  // kCoverage: seconds a view costs besides travel: the hover before the
  // photo and the photo (FlightTimeModelOptions hover_time_s +
  // photo_time_s). > 0, finite.
  double service_time_s = 3.0;
  // kCoverage: travel in the cost: the rest-to-rest time, at cruise_speed_mps
  // and acceleration_mps2, from the nearest chosen view (or the start).
  // Off: every view costs service_time_s.
  bool travel_in_cost = true;
  double cruise_speed_mps = 5.0;   // > 0, finite (FlightTimeModelOptions')
  double acceleration_mps2 = 2.0;  // > 0, finite
  // kCoverage: run the removal step (off only to measure what it gives).
  bool remove_redundant = true;
  // kCoverage: passes of the swap step, >= 0 (0: no swaps), <= 100.
  int max_swap_passes = 2;
  // kCoverage: the swap step stops after this many seconds, >= 0, finite;
  // 0 = no time limit (the passes end it: the same inputs then give the
  // same views on any machine).
  double swap_time_limit_s = 0.0;
  // kCoverage: candidates tried as the replacement of a chosen view in a
  // swap: those that see most of what only it gives. >= 1, <= 10000.
  int swap_candidates = 16;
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

// What the selection starts from besides the candidates.
struct SelectionContext {
  // Photos already taken: what they see counts towards f (a sample one of
  // them sees needs one more view), and they cost nothing. Their cameras
  // may differ from the candidates' camera.
  std::span<const ObservingCamera> existing;
  // Where the flights start (the hover over home), ENU metres: the first
  // view's travel is measured from it. Without it the first view travels
  // nothing.
  std::optional<Eigen::Vector3d> start;
};

// A target none of whose samples any candidate sees.
struct UnseenTarget {
  int target = -1;
  double area_m2 = 0.0;  // its sample area
};

struct ViewSelectionResult {
  // Indices into the candidates, in the order they were chosen (the
  // greedy's order; views a swap brought in come last); no index twice.
  std::vector<int> chosen;
  // Sample area covered (level 2: two views, triangulation angle) by the
  // chosen views and the existing photos, m^2: the coverage the selection
  // expects.
  double covered_area_m2 = 0.0;
  // Sample area seen by at least one of them, m^2.
  double single_view_area_m2 = 0.0;
  // Of covered_area_m2, what the existing photos cover alone, m^2.
  double existing_covered_area_m2 = 0.0;
  // What all candidates and the existing photos together cover, m^2: the
  // most any selection could reach.
  double achievable_area_m2 = 0.0;
  // Sum of all sample areas, m^2.
  double total_area_m2 = 0.0;
  // Targets no candidate sees at all (ascending), with their area.
  std::vector<UnseenTarget> unseen_targets;
  // Chosen views whose candidate belongs to each target (size = targets).
  std::vector<int> views_per_target;
  // kCoverage: views the greedy chose, the removal pass dropped (the
  // cascades after swaps included), and swaps made.
  int greedy_views = 0;
  int removed_views = 0;
  int swaps = 0;
  // The cost model's estimate for the chosen views: service time plus the
  // travel from each view's nearest chosen neighbour (or the start), s.
  double estimated_time_s = 0.0;
  // (candidate, sample) pairs found visible; the size of the sparse
  // visibility table.
  int64_t num_visible_pairs = 0;
  // Seconds per step: visibility, greedy, removal, swaps (kCoverage) or
  // choice (kThesis), figures. Not part of any file: the same inputs give
  // the same views, not the same times.
  std::vector<std::pair<std::string, double>> seconds;
};

// Chooses views among `candidates` (CameraCones output: candidates[i].target
// indexes `targets`) by options.method; see the file comment. Visibility of
// every (capped, see max_samples_per_target) sample from every candidate and
// existing photo is computed once, in parallel (OpenMP), and stored
// sparsely; only targets whose samples can lie within the GSD range of a
// view are tested (a KD-tree over the targets' sample balls finds them).
// Deterministic: the same inputs and options give the same result for any
// thread count (ties go to the lower candidate index), unless
// swap_time_limit_s ends the swaps.
// Degenerate input: no candidates give an empty choice; targets without
// samples add nothing.
// Errors (INVALID_ARGUMENT): options.Check(); an invalid camera; a
// candidate whose target is out of range or whose position is not finite
// ("candidate 7: ..."); an existing photo with an invalid camera or a
// non-finite pose ("existing photo 3: ..."); a non-finite start; a target
// whose sample arrays differ in size, or with a non-finite sample, a zero
// normal or a negative area ("target 2, sample 5: ...").
StatusOr<ViewSelectionResult> SelectViews(std::span<const CandidateView> candidates,
                                          std::span<const ViewTarget> targets, const Camera& camera,
                                          const RayCaster& mesh,
                                          const ViewSelectionOptions& options,
                                          const SelectionContext& context = {});

}  // namespace scanplan
