#pragma once

// View planning from end to end (thesis section 2.3): the surface that needs
// photos, its clusters, the camera cones and the chosen views, as one call
// for `scanplan views` and the scan loop.
//
//   mesh (+ the photos so far) --> deficient surface (analysis/deficiency.h;
//   or every triangle / point with target_all) --> cropped to the ROI -->
//   DBSCAN clusters (clustering/dbscan.h) --> camera cones around each
//   cluster's look-at (camera_cones.h) --> chosen views (view_selection.h).
//
// A point cloud (no triangles) is planned in full-coverage mode only: every
// point is a target (its own normal, or one from its neighbours turned
// outward by propagation, analysis/orient_normals.h), and each becomes a
// small splat triangle for the ray tests, whose lines of sight ignore their
// last two splat radii. Frames: local ENU metres.

#include <Eigen/Core>
#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <variant>
#include <vector>

#include "scanplan/analysis/deficiency.h"
#include "scanplan/clustering/dbscan.h"
#include "scanplan/geometry/camera.h"
#include "scanplan/geometry/mesh.h"
#include "scanplan/geometry/point_predicate.h"
#include "scanplan/geometry/polygon.h"
#include "scanplan/util/status.h"
#include "scanplan/viewpoints/camera_cones.h"
#include "scanplan/viewpoints/view_plan.h"
#include "scanplan/viewpoints/view_selection.h"

namespace scanplan {

struct PlanViewsOptions {
  // The ground sample distance wanted, metres per pixel (> 0): it sets the
  // cones' distance, the selection's GSD test and the subdivision (flagged
  // triangles are split to a quarter of the camera's footprint there).
  double target_gsd_m_per_px = 0.01;
  // Every triangle (or point) is a target, not only the deficient ones.
  bool target_all = false;
  // Only targets whose x, y lie in this polygon are planned for (the others
  // are counted as outside the ROI). Empty = no limit.
  Polygon2d roi;
  // Where candidate camera positions may lie (x, y). Empty = inside `roi`.
  // The scan loop passes its flight region, the ROI grown by a margin: the
  // outer face of a wall near the ROI's edge is seen from outside it, at
  // the target GSD's distance.
  Polygon2d view_region;
  // Take-off point, kept in the plan; for point clouds also the side the
  // normals face.
  std::optional<Eigen::Vector3d> home;
  // A target left with fewer than two flyable candidates inside the
  // practical angle (cones.practical_angle_deg) takes the candidates of this
  // wider cone instead, when it gives more: a wall inside a room seen only
  // through its doorway, a floor seen past columns. Coverage needs two views
  // per sample (coverage.h allows 60 degrees of incidence), and the ring
  // past the practical angle is the only place such a target has them.
  // Degrees, in (0, 90); at or below the practical angle: off.
  double wide_angle_deg = 55.0;
  // Candidates lie on each target's cone at the target GSD's distance times
  // each of these factors: farther, one photo sees more surface, and the
  // selection's GSD test (up to selection.gsd_tolerance times the target)
  // still holds near the look-at; nearer (below 1), a view sees into
  // openings and under overhangs, at a finer GSD. Each in [0.1,
  // selection.gsd_tolerance], not empty; a ring nearer than the clearance
  // only loses its candidates.
  std::vector<double> distance_factors = {1.0, 1.2};
  // Each cluster is cut into pieces by cubes of this fraction of the
  // photo's shorter footprint side at the target GSD (4.8 m for 640 x 480
  // at 2 cm), each piece a look-at with its own cones: a cluster of
  // DBSCAN's MaxPoints points spans up to hundreds of square metres, and
  // views round one look-at see only its middle. In (0, 10].
  double piece_footprint_fraction = 1.0;
  // Candidates nearly repeating an earlier one (camera centres in the same
  // cell of merge_cell_m, viewing directions within merge_angle_deg) are
  // dropped before the selection: overlapping cones of neighbouring
  // clusters propose the same views. Metres (>= 0; 0 = keep all) and
  // degrees (in [0, 90]).
  double merge_cell_m = 3.5;
  double merge_angle_deg = 20.0;
  // Orientation hypotheses: a preview's triangles bridge the gaps between
  // sparse points, so near the ground and at edges its normals are often
  // tens of degrees off the truth (a slope from a wall's top to the
  // ground where the wall stands upright). Each target sample is also
  // scored as upright (its normal turned level) and as level (facing up),
  // where those differ from its own by more than 10 degrees, with this
  // times its area: most built surfaces are one or the other. Hypotheses
  // steer the selection only; the coverage figures leave them out. >= 0,
  // <= 10; 0 = off.
  double hypothesis_weight = 1.0;
  // The stages' options. The GSD fields (deficiency.target_gsd_m_per_px,
  // deficiency.max_subdivided_edge_m, cones.target_gsd_m_per_px,
  // selection.target_gsd_m_per_px) and deficiency.target_all are set from
  // the fields above; Check() refuses one set to anything else.
  DeficiencyOptions deficiency;
  DbscanOptions dbscan;
  CameraConeOptions cones;
  ViewSelectionOptions selection;

  // OK, or INVALID_ARGUMENT naming the field (the stages' own Check()).
  Status Check() const;
};

struct PlanViewsResult {
  // The chosen views and the planning report (surface classes, outside the
  // ROI, clusters with look-at, normal, area, candidates and views,
  // rejections, covered area). No timings: the same inputs give the same
  // plan, byte for byte.
  ViewPlan plan;
  // For inspection: the targets coloured by cluster (grey = noise), then the
  // chosen cameras in white.
  PointCloud inspection;
  std::array<DeficiencyResult::ClassTotal, 3> totals{};  // indexed by SurfaceClass
  // The deficient triangles only the multi-view test flagged
  // (DeficiencyOptions::require_covered; part of totals[kDeficient]).
  DeficiencyResult::ClassTotal uncovered;
  int num_targets = 0;  // planned for (inside the ROI)
  double outside_roi_area_m2 = 0.0;
  int num_clusters = 0;
  int num_noise = 0;
  int num_candidates = 0;        // kept by the cones, `flyable` and the merge
  int rejected_not_flyable = 0;  // the practical cone's candidates `flyable` refused
  // Targets that took the wide cone's candidates (PlanViewsOptions::wide_angle_deg).
  int widened_targets = 0;
  // Candidates dropped as near repeats (PlanViewsOptions::merge_cell_m).
  int merged_candidates = 0;
  // A point cloud without normals: estimated normals the outward
  // propagation turned round, and those it could not reach (left facing
  // `home` or up).
  int normals_flipped = 0;
  int normals_unoriented = 0;
  ViewSelectionResult selection;
  // Seconds per stage: deficiency, clustering, camera_cones, selection; then
  // the selection's own steps as "selection/<step>" (parts of
  // "selection", not to be added to it).
  std::vector<std::pair<std::string, double>> seconds;
};

// Plans views for `surface` with `camera`; `observed` are the photos taken
// so far (for the textureless test, and what they cover counts in the
// selection; may be empty). The views keep
// options.cones.clearance_m from the surface. With `flyable`, only the
// candidates it accepts are offered to the selection, so a target whose
// best view the drone cannot reach gets the best one it can (rather than a
// view the flight planner drops later). Errors (INVALID_ARGUMENT): options.Check(); an
// invalid camera; a point cloud without target_all ("the triangle-size test needs a mesh"); the
// stages' own errors.
StatusOr<PlanViewsResult> PlanViews(const std::variant<TriangleMesh, PointCloud>& surface,
                                    const std::vector<ObservingCamera>& observed,
                                    const Camera& camera, const PlanViewsOptions& options,
                                    const PointPredicate& flyable = {});

}  // namespace scanplan
