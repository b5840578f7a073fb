#include "scanplan/viewpoints/plan_views.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <memory>
#include <numbers>
#include <tuple>
#include <unordered_map>

#include "scanplan/analysis/orient_normals.h"
#include "scanplan/analysis/targets.h"
#include "scanplan/geometry/raycaster.h"
#include "scanplan/io/json_fields.h"
#include "scanplan/util/timer.h"

namespace scanplan {
namespace {

using nlohmann::ordered_json;

// Drops the candidates `flyable` refuses (none without it), keeping the
// order; returns how many it dropped.
int KeepFlyable(const PointPredicate& flyable, std::vector<CandidateView>* candidates) {
  if (!flyable) return 0;
  const int64_t n = static_cast<int64_t>(candidates->size());
  std::vector<char> keep(candidates->size());
#pragma omp parallel for schedule(dynamic, 256)
  for (int64_t i = 0; i < n; ++i) keep[i] = flyable((*candidates)[i].position) ? 1 : 0;
  std::vector<CandidateView> kept;
  kept.reserve(candidates->size());
  for (int64_t i = 0; i < n; ++i) {
    if (keep[i] != 0) kept.push_back(std::move((*candidates)[i]));
  }
  const int dropped = static_cast<int>(n - static_cast<int64_t>(kept.size()));
  *candidates = std::move(kept);
  return dropped;
}

// Drops every candidate that another, earlier one nearly repeats: camera
// centres in the same cell of `cell_m` and viewing directions within
// `angle_deg` (the clusters of one wall propose nearly the same views from
// their overlapping cones; the selection gains nothing from the copies but
// pays their visibility rays). Keeps the order; returns how many it
// dropped. cell_m = 0: none.
int MergeNearDuplicates(double cell_m, double angle_deg, std::vector<CandidateView>* candidates) {
  if (!(cell_m > 0.0)) return 0;
  const double cos_max = std::cos(angle_deg * std::numbers::pi / 180.0);
  struct CellKey {
    int64_t x, y, z;
    bool operator==(const CellKey&) const = default;
  };
  struct CellHash {
    size_t operator()(const CellKey& k) const {
      return std::hash<int64_t>()(k.x * 73856093 ^ k.y * 19349663 ^ k.z * 83492791);
    }
  };
  std::unordered_map<CellKey, std::vector<int>, CellHash> kept_in_cell;  // indices into `kept`
  std::vector<CandidateView> kept;
  std::vector<Eigen::Vector3d> directions;  // of `kept`
  kept.reserve(candidates->size());
  for (CandidateView& view : *candidates) {
    const Eigen::Vector3d direction = (view.look_at - view.position).normalized();
    const CellKey key{static_cast<int64_t>(std::floor(view.position.x() / cell_m)),
                      static_cast<int64_t>(std::floor(view.position.y() / cell_m)),
                      static_cast<int64_t>(std::floor(view.position.z() / cell_m))};
    std::vector<int>& in_cell = kept_in_cell[key];
    const bool repeated = std::any_of(in_cell.begin(), in_cell.end(), [&](int k) {
      return directions[k].dot(direction) >= cos_max;
    });
    if (repeated) continue;
    in_cell.push_back(static_cast<int>(kept.size()));
    directions.push_back(direction);
    kept.push_back(std::move(view));
  }
  const int dropped = static_cast<int>(candidates->size() - kept.size());
  *candidates = std::move(kept);
  return dropped;
}

// The members of a cluster grouped by the cube of edge `cell_m` their
// position falls in, cubes in (x, y, z) order, members ascending in each: a
// cluster's pieces, each at most cell_m * sqrt 3 across.
std::vector<std::vector<int>> SplitIntoCells(const std::vector<int>& members,
                                             const std::vector<SurfaceTarget>& targets,
                                             double cell_m) {
  std::map<std::tuple<int64_t, int64_t, int64_t>, std::vector<int>> cells;
  for (const int member : members) {
    const Eigen::Vector3d& p = targets[member].position;
    cells[{static_cast<int64_t>(std::floor(p.x() / cell_m)),
           static_cast<int64_t>(std::floor(p.y() / cell_m)),
           static_cast<int64_t>(std::floor(p.z() / cell_m))}]
        .push_back(member);
  }
  std::vector<std::vector<int>> out;
  out.reserve(cells.size());
  for (auto& [key, cell] : cells) out.push_back(std::move(cell));
  return out;
}

std::vector<int> CandidatesPerTarget(const std::vector<CandidateView>& candidates,
                                     size_t num_targets) {
  std::vector<int> count(num_targets, 0);
  for (const CandidateView& view : candidates) ++count[view.target];
  return count;
}

// A distinct, stable colour per cluster (golden-ratio hue steps).
Eigen::Vector3f ClusterColor(int cluster) {
  if (cluster < 0) return Eigen::Vector3f(0.4f, 0.4f, 0.4f);
  const float h = static_cast<float>(std::fmod(cluster * 0.618033988749895, 1.0)) * 6.0f;
  const float x = 1.0f - std::abs(std::fmod(h, 2.0f) - 1.0f);
  const int sector = static_cast<int>(h);
  const Eigen::Vector3f rgb[6] = {{1, x, 0}, {x, 1, 0}, {0, 1, x}, {0, x, 1}, {x, 0, 1}, {1, 0, x}};
  return rgb[std::min(sector, 5)] * 0.9f;
}

// One small triangle per point target, in its tangent plane, of twice the
// point's area (neighbouring splats overlap, so rays cannot slip between
// them): a stand-in surface for the ray tests when the input is a point
// cloud (surface splatting; no meshing needed).
// The circumradius of a splat triangle of twice `area_m2` (an equilateral
// triangle of circumradius r has area 3 sqrt(3) / 4 r^2).
double SplatRadius(double area_m2) {
  return std::sqrt(std::max(2.0 * area_m2, 1e-8) * 4.0 / (3.0 * std::sqrt(3.0)));
}

TriangleMesh SplatMesh(const std::vector<SurfaceTarget>& targets) {
  TriangleMesh mesh;
  for (const SurfaceTarget& t : targets) {
    const Eigen::Vector3d n = t.normal.normalized();
    const Eigen::Vector3d u = n.unitOrthogonal();
    const Eigen::Vector3d v = n.cross(u);
    const double r = SplatRadius(t.area_m2);
    const int base = static_cast<int>(mesh.positions.size());
    for (int k = 0; k < 3; ++k) {
      const double angle = 2.0 * std::numbers::pi * k / 3.0;
      mesh.positions.push_back(t.position + r * (std::cos(angle) * u + std::sin(angle) * v));
    }
    mesh.triangles.emplace_back(base, base + 1, base + 2);
  }
  return mesh;
}

void AddSample(const Eigen::Vector3d& position, const Eigen::Vector3d& normal, double area,
               bool hypothesis, ViewTarget* target) {
  target->sample_positions.push_back(position);
  target->sample_normals.push_back(normal);
  target->sample_areas.push_back(area);
  target->sample_is_hypothesis.push_back(hypothesis ? 1 : 0);
}

// The other orientations the true surface under a sample with unit normal
// n may have (PlanViewsOptions::hypothesis_weight): upright (n turned
// level, when n is at least 10 degrees from level and from vertical) and
// level (straight up, when n faces up between 11 and 80 degrees from
// vertical).
std::vector<Eigen::Vector3d> OrientationHypotheses(const Eigen::Vector3d& n) {
  constexpr double kSin10 = 0.17364817766693033;
  std::vector<Eigen::Vector3d> out;
  const double horizontal = n.head<2>().norm();
  if (std::abs(n.z()) >= kSin10 && horizontal > 0.2) {
    out.emplace_back(n.x() / horizontal, n.y() / horizontal, 0.0);
  }
  if (n.z() > 0.2 && n.z() < 0.98) out.push_back(Eigen::Vector3d::UnitZ());
  return out;
}

// What the selection expects of its views, on the targets' samples.
ordered_json SelectionJson(const ViewSelectionResult& selection) {
  const double total = selection.total_area_m2;
  return {{"target_area_m2", total},
          {"covered_area_m2", selection.covered_area_m2},
          {"covered_fraction", total > 0.0 ? selection.covered_area_m2 / total : 0.0},
          {"single_view_area_m2", selection.single_view_area_m2},
          {"existing_covered_area_m2", selection.existing_covered_area_m2},
          {"achievable_area_m2", selection.achievable_area_m2},
          {"greedy_views", selection.greedy_views},
          {"removed_views", selection.removed_views},
          {"swaps", selection.swaps},
          {"estimated_time_s", selection.estimated_time_s}};
}

// The options with the GSD and target_all fields filled in from the top.
PlanViewsOptions Resolved(const PlanViewsOptions& options, const Camera& camera) {
  PlanViewsOptions o = options;
  const double gsd = options.target_gsd_m_per_px;
  // Flagged triangles are split to a quarter of the footprint's shorter
  // side, so each cluster point is well inside one photo.
  o.deficiency.max_subdivided_edge_m = std::min(camera.width, camera.height) * gsd / 4.0;
  o.deficiency.target_gsd_m_per_px = gsd;
  o.deficiency.target_all = options.target_all;
  o.cones.target_gsd_m_per_px = gsd;
  o.selection.target_gsd_m_per_px = gsd;
  return o;
}

}  // namespace

Status PlanViewsOptions::Check() const {
  // The stages' GSD fields follow target_gsd_m_per_px (Resolved): one a
  // caller set otherwise would be overwritten, so it is refused instead.
  for (const auto& [name, value, fallback] :
       {std::tuple<const char*, double, double>{"deficiency.target_gsd_m_per_px",
                                                deficiency.target_gsd_m_per_px,
                                                DeficiencyOptions{}.target_gsd_m_per_px},
        {"cones.target_gsd_m_per_px", cones.target_gsd_m_per_px,
         CameraConeOptions{}.target_gsd_m_per_px},
        {"selection.target_gsd_m_per_px", selection.target_gsd_m_per_px,
         ViewSelectionOptions{}.target_gsd_m_per_px}}) {
    if (value != fallback && value != target_gsd_m_per_px) {
      return InvalidArgumentError(
          fmt::format("PlanViewsOptions::{} = {} would be overwritten: the stages' GSD follows "
                      "target_gsd_m_per_px (= {}); set that one",
                      name, value, target_gsd_m_per_px));
    }
  }
  if (deficiency.target_all && !target_all) {
    return InvalidArgumentError(
        "PlanViewsOptions::deficiency.target_all is set from target_all; set that one");
  }
  if (!(target_gsd_m_per_px > 0.0) || !std::isfinite(target_gsd_m_per_px)) {
    return InvalidArgumentError(fmt::format(
        "PlanViewsOptions::target_gsd_m_per_px = {} must be > 0 and finite (metres per pixel)",
        target_gsd_m_per_px));
  }
  if (!(piece_footprint_fraction > 0.0 && piece_footprint_fraction <= 10.0)) {
    return InvalidArgumentError(
        fmt::format("PlanViewsOptions::piece_footprint_fraction = {} must be in (0, 10]",
                    piece_footprint_fraction));
  }
  if (!(merge_cell_m >= 0.0) || !std::isfinite(merge_cell_m)) {
    return InvalidArgumentError(fmt::format(
        "PlanViewsOptions::merge_cell_m = {} must be >= 0 and finite (0 = keep every candidate)",
        merge_cell_m));
  }
  if (!(merge_angle_deg >= 0.0 && merge_angle_deg <= 90.0)) {
    return InvalidArgumentError(fmt::format(
        "PlanViewsOptions::merge_angle_deg = {} must be in [0, 90] degrees", merge_angle_deg));
  }
  if (!(hypothesis_weight >= 0.0 && hypothesis_weight <= 10.0)) {
    return InvalidArgumentError(fmt::format(
        "PlanViewsOptions::hypothesis_weight = {} must be in [0, 10] (0 = no orientation "
        "hypotheses)",
        hypothesis_weight));
  }
  if (distance_factors.empty()) {
    return InvalidArgumentError(
        "PlanViewsOptions::distance_factors is empty: give at least 1 (the target GSD's "
        "distance)");
  }
  for (const double factor : distance_factors) {
    if (!(factor >= 0.1 && factor <= selection.gsd_tolerance)) {
      return InvalidArgumentError(fmt::format(
          "PlanViewsOptions::distance_factors holds {}: each must be in [0.1, "
          "selection.gsd_tolerance = {}] (farther, the look-at itself is coarser than the GSD "
          "allows)",
          factor, selection.gsd_tolerance));
    }
  }
  if (!(wide_angle_deg > 0.0 && wide_angle_deg < 90.0)) {
    return InvalidArgumentError(fmt::format(
        "PlanViewsOptions::wide_angle_deg = {} must be in (0, 90) degrees (at or below the "
        "practical angle: off)",
        wide_angle_deg));
  }
  RETURN_IF_ERROR(dbscan.Check());
  RETURN_IF_ERROR(cones.Check());
  RETURN_IF_ERROR(selection.Check());
  return OkStatus();
}

StatusOr<PlanViewsResult> PlanViews(const std::variant<TriangleMesh, PointCloud>& surface,
                                    const std::vector<ObservingCamera>& observed,
                                    const Camera& camera, const PlanViewsOptions& options,
                                    const PointPredicate& flyable) {
  RETURN_IF_ERROR(options.Check());
  RETURN_IF_ERROR(camera.Validate().WithContext("PlanViews: camera"));
  // A GSD finer than the clearance allows: every candidate would lie
  // closer to its look-at, on the surface, than the clearance.
  const double farthest_factor =
      *std::max_element(options.distance_factors.begin(), options.distance_factors.end());
  const double distance_m = camera.DistanceForGsd(options.target_gsd_m_per_px * farthest_factor);
  if (distance_m < options.cones.clearance_m) {
    return InvalidArgumentError(fmt::format(
        "PlanViewsOptions::target_gsd_m_per_px = {} puts the views {:.2f} m from the surface "
        "with this camera, closer than the clearance cones.clearance_m = {} m: the finest GSD "
        "that keeps the clearance is {:.4g} m/px",
        options.target_gsd_m_per_px, distance_m, options.cones.clearance_m,
        camera.GsdAtDistance(options.cones.clearance_m) / farthest_factor));
  }
  PlanViewsOptions o = Resolved(options, camera);
  RETURN_IF_ERROR(o.deficiency.Check());
  PlanViewsResult result;
  Timer timer;
  auto mark = [&](const char* stage) {
    result.seconds.emplace_back(stage, timer.ElapsedSeconds());
    timer.Restart();
  };

  // ---- 1. Targets: the deficient surface (or all of it).
  std::vector<SurfaceTarget> targets;
  // A mesh target's triangle corners (empty for a point cloud): samples
  // near them keep the views from missing a face's edges.
  std::vector<std::array<Eigen::Vector3d, 3>> corners;
  std::unique_ptr<RayCaster> caster;
  if (const auto* cloud = std::get_if<PointCloud>(&surface)) {
    if (!o.target_all) {
      return InvalidArgumentError(fmt::format(
          "the surface is a point cloud ({} points, no triangles); the triangle-size test "
          "needs a mesh: plan full coverage of the points (target all)",
          cloud->size()));
    }
    // Normals from the 10 nearest neighbours, facing up out of the scene
    // (or towards home); each point becomes a small disc-like triangle for
    // the line-of-sight and clearance tests.
    const Eigen::AlignedBox3d box = cloud->BoundingBox();
    const Eigen::Vector3d hint =
        o.home.value_or(box.center() + Eigen::Vector3d(0, 0, 2.0 * box.sizes().norm()));
    ASSIGN_OR_RETURN(targets, TargetsFromPointCloud(*cloud, 10, hint));
    if (cloud->normals.size() != cloud->size()) {
      // Estimated normals: one side for the whole surface, outward
      // (orient_normals.h); the hint only where the propagation cannot go.
      ASSIGN_OR_RETURN(const OrientNormalsResult oriented, OrientNormalsByPropagation(targets, 10));
      result.normals_flipped = oriented.flipped;
      result.normals_unoriented = oriented.unoriented;
    }
    ASSIGN_OR_RETURN(caster, RayCaster::Build(SplatMesh(targets)));
    // A look-at on a curved surface of splats is not hidden by its own
    // neighbours: lines of sight ignore their last two splat radii.
    std::vector<double> radii;
    radii.reserve(targets.size());
    for (const SurfaceTarget& t : targets) radii.push_back(SplatRadius(t.area_m2));
    std::nth_element(radii.begin(), radii.begin() + radii.size() / 2, radii.end());
    const double tolerance = radii.empty() ? 0.0 : 2.0 * radii[radii.size() / 2];
    o.cones.line_of_sight_tolerance_m = std::max(o.cones.line_of_sight_tolerance_m, tolerance);
    o.selection.line_of_sight_tolerance_m =
        std::max(o.selection.line_of_sight_tolerance_m, tolerance);
    auto& deficient = result.totals[static_cast<int>(SurfaceClass::kDeficient)];
    deficient.triangles = static_cast<int>(targets.size());
    for (const SurfaceTarget& t : targets) deficient.area_m2 += t.area_m2;
  } else {
    const TriangleMesh& mesh = std::get<TriangleMesh>(surface);
    ASSIGN_OR_RETURN(caster, RayCaster::Build(mesh));
    ASSIGN_OR_RETURN(const DeficiencyResult deficiency,
                     FindDeficientSurface(mesh, observed, o.deficiency, caster.get()));
    targets = TargetsFromDeficiency(deficiency);
    corners.reserve(targets.size());
    for (const SurfaceTarget& t : targets) {
      const Eigen::Vector3i& f = deficiency.mesh.triangles[t.triangle];
      corners.push_back({deficiency.mesh.positions[f[0]], deficiency.mesh.positions[f[1]],
                         deficiency.mesh.positions[f[2]]});
    }
    result.totals = deficiency.totals;
    result.uncovered = deficiency.uncovered;
  }
  // Only the surface inside the ROI is planned for: the preview mesh of a
  // survey reaches well beyond it, and a target outside it could only be
  // seen from outside.
  int outside_roi_targets = 0;
  if (!o.roi.vertices.empty()) {
    size_t kept = 0;
    for (size_t i = 0; i < targets.size(); ++i) {
      if (!Contains(o.roi, targets[i].position.head<2>())) {
        ++outside_roi_targets;
        result.outside_roi_area_m2 += targets[i].area_m2;
        continue;
      }
      targets[kept] = targets[i];
      if (!corners.empty()) corners[kept] = corners[i];
      ++kept;
    }
    targets.resize(kept);
    if (!corners.empty()) corners.resize(kept);
  }
  result.num_targets = static_cast<int>(targets.size());
  mark("deficiency");

  // ---- 2. Clusters.
  std::vector<ClusterPoint> points;
  points.reserve(targets.size());
  for (const SurfaceTarget& t : targets) {
    points.push_back(
        {.position = t.position, .normal = t.normal, .weight = std::max(t.area_m2, 1e-12)});
  }
  ASSIGN_OR_RETURN(const DbscanResult clusters, Dbscan(points, o.dbscan));
  result.num_clusters = static_cast<int>(clusters.clusters.size());
  result.num_noise = clusters.num_noise;
  mark("clustering");

  // ---- 3. Camera cones, one per piece of a cluster no wider than the
  // photo's footprint allows (a cluster of DBSCAN's MaxPoints can span
  // hundreds of square metres, which no view near its one look-at sees).
  // The look-at point is the piece's centroid snapped onto the surface (a
  // curved piece's centroid lies inside it, where no line of sight reaches).
  const double piece_m =
      o.piece_footprint_fraction * std::min(camera.width, camera.height) * o.target_gsd_m_per_px;
  std::vector<ViewTarget> view_targets;
  std::vector<int> target_cluster;  // the cluster each view target is a piece of
  for (size_t c = 0; c < clusters.clusters.size(); ++c) {
    const Cluster& cluster = clusters.clusters[c];
    for (const std::vector<int>& piece : SplitIntoCells(cluster.members, targets, piece_m)) {
      Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
      Eigen::Vector3d normal = Eigen::Vector3d::Zero();
      double weight = 0.0;
      for (const int member : piece) {
        const double w = std::max(targets[member].area_m2, 1e-12);
        centroid += w * targets[member].position;
        normal += w * targets[member].normal;
        weight += w;
      }
      centroid /= weight;
      normal = normal.norm() > 1e-9 ? Eigen::Vector3d(normal.normalized()) : cluster.mean_normal;
      ViewTarget target{.look_at = caster->ClosestPoint(centroid).point, .normal = normal};
      for (const int member : piece) {
        const SurfaceTarget& t = targets[member];
        if (corners.empty()) {
          AddSample(t.position, t.normal, t.area_m2, false, &target);
        } else {
          // Half the area at the centroid, a sixth near each corner (a
          // tenth of the way in, so a corner shared by faces at an edge is
          // not a sample of both).
          AddSample(t.position, t.normal, 0.5 * t.area_m2, false, &target);
          for (const Eigen::Vector3d& corner : corners[member]) {
            AddSample(corner + 0.1 * (t.position - corner), t.normal, t.area_m2 / 6.0, false,
                      &target);
          }
        }
        if (o.hypothesis_weight > 0.0) {
          for (const Eigen::Vector3d& h : OrientationHypotheses(targets[member].normal)) {
            AddSample(targets[member].position, h, o.hypothesis_weight * targets[member].area_m2,
                      true, &target);
          }
        }
      }
      view_targets.push_back(std::move(target));
      target_cluster.push_back(static_cast<int>(c));
    }
  }
  // The cones test the look-at against the same polygon (the targets are
  // already cut to the ROI).
  CameraConeStats cone_stats;
  const Polygon2d& view_region = o.view_region.vertices.empty() ? o.roi : o.view_region;
  std::vector<CandidateView> candidates;
  std::vector<char> widened(view_targets.size(), 0);
  for (const double factor : o.distance_factors) {
    // The cones at this distance: the target GSD's times the factor.
    CameraConeOptions cones = o.cones;
    cones.target_gsd_m_per_px = o.target_gsd_m_per_px * factor;
    CameraConeStats stats;
    ASSIGN_OR_RETURN(std::vector<CandidateView> ring,
                     CameraCones(view_targets, camera, *caster, view_region, cones, &stats));
    result.rejected_not_flyable += KeepFlyable(flyable, &ring);
    cone_stats.candidates_tried += stats.candidates_tried;
    cone_stats.rejected_line_of_sight += stats.rejected_line_of_sight;
    cone_stats.rejected_clearance += stats.rejected_clearance;
    cone_stats.rejected_roi += stats.rejected_roi;
    cone_stats.rejected_pitch += stats.rejected_pitch;
    cone_stats.rejected_height += stats.rejected_height;
    const std::vector<int> per_target = CandidatesPerTarget(ring, view_targets.size());

    // The wide cone for the targets the practical one leaves with fewer
    // than two flyable candidates at this distance.
    if (o.wide_angle_deg > o.cones.practical_angle_deg) {
      std::vector<int> narrow;  // indices into view_targets
      std::vector<ViewTarget> narrow_targets;
      for (size_t t = 0; t < view_targets.size(); ++t) {
        if (per_target[t] < 2) {
          narrow.push_back(static_cast<int>(t));
          narrow_targets.push_back(view_targets[t]);
        }
      }
      CameraConeOptions wide = cones;
      wide.practical_angle_deg = o.wide_angle_deg;
      ASSIGN_OR_RETURN(std::vector<CandidateView> wide_candidates,
                       CameraCones(narrow_targets, camera, *caster, view_region, wide));
      KeepFlyable(flyable, &wide_candidates);
      const std::vector<int> wide_per_target =
          CandidatesPerTarget(wide_candidates, narrow_targets.size());
      std::vector<char> widen(view_targets.size(), 0);
      for (size_t i = 0; i < narrow.size(); ++i) {
        if (wide_per_target[i] > per_target[narrow[i]]) widen[narrow[i]] = widened[narrow[i]] = 1;
      }
      std::erase_if(ring, [&](const CandidateView& view) { return widen[view.target] != 0; });
      for (CandidateView& view : wide_candidates) {
        view.target = narrow[view.target];
        if (widen[view.target] != 0) ring.push_back(std::move(view));
      }
    }
    for (CandidateView& view : ring) candidates.push_back(std::move(view));
  }
  // Target order (each target's rings in factor order, nearest the axis
  // first), so the selection's ties do not depend on the factors' order.
  std::stable_sort(
      candidates.begin(), candidates.end(),
      [](const CandidateView& a, const CandidateView& b) { return a.target < b.target; });
  result.widened_targets = static_cast<int>(std::count(widened.begin(), widened.end(), 1));
  result.merged_candidates = MergeNearDuplicates(o.merge_cell_m, o.merge_angle_deg, &candidates);
  const std::vector<int> per_target = CandidatesPerTarget(candidates, view_targets.size());
  result.num_candidates = static_cast<int>(candidates.size());
  mark("camera_cones");

  // ---- 4. Views.
  ASSIGN_OR_RETURN(result.selection,
                   SelectViews(candidates, view_targets, camera, *caster, o.selection,
                               SelectionContext{.existing = observed, .start = o.home}));
  const ViewSelectionResult& selection = result.selection;
  mark("selection");
  for (const auto& [step, seconds] : selection.seconds) {
    result.seconds.emplace_back("selection/" + step, seconds);
  }

  // ---- The plan and its report.
  ordered_json classes = ordered_json::object();
  for (int c = 0; c < 3; ++c) {
    classes[std::string(SurfaceClassName(static_cast<SurfaceClass>(c)))] = {
        {"triangles", result.totals[c].triangles}, {"area_m2", result.totals[c].area_m2}};
  }
  // Of the deficient surface, what only the multi-view test flagged.
  classes["deficient_uncovered"] = {{"triangles", result.uncovered.triangles},
                                    {"area_m2", result.uncovered.area_m2}};
  // Per cluster: its pieces, candidates and views summed.
  std::vector<int> pieces(clusters.clusters.size(), 0);
  std::vector<int> cluster_candidates(clusters.clusters.size(), 0);
  std::vector<int> cluster_views(clusters.clusters.size(), 0);
  for (size_t t = 0; t < view_targets.size(); ++t) {
    ++pieces[target_cluster[t]];
    cluster_candidates[target_cluster[t]] += per_target[t];
    cluster_views[target_cluster[t]] += selection.views_per_target[t];
  }
  ordered_json cluster_json = ordered_json::array();
  for (size_t i = 0; i < clusters.clusters.size(); ++i) {
    const Cluster& c = clusters.clusters[i];
    cluster_json.push_back({{"id", i},
                            {"centroid", Vec3Json(c.centroid)},
                            {"look_at", Vec3Json(caster->ClosestPoint(c.centroid).point)},
                            {"normal", Vec3Json(c.mean_normal)},
                            {"area_m2", c.weight},
                            {"points", c.members.size()},
                            {"pieces", pieces[i]},
                            {"candidates", cluster_candidates[i]},
                            {"views", cluster_views[i]}});
  }
  ordered_json unseen = ordered_json::array();
  for (const UnseenTarget& t : selection.unseen_targets) {
    unseen.push_back({{"cluster", target_cluster[t.target]},
                      {"look_at", Vec3Json(view_targets[t.target].look_at)},
                      {"area_m2", t.area_m2}});
  }
  ViewPlan& plan = result.plan;
  plan = ViewPlan{.camera = camera,
                  .gsd_m_per_px = o.target_gsd_m_per_px,
                  .clearance_m = o.cones.clearance_m,
                  .home = o.home};
  for (size_t i = 0; i < selection.chosen.size(); ++i) {
    const CandidateView& v = candidates[selection.chosen[i]];
    plan.views.push_back({.id = static_cast<int>(i),
                          .position = v.position,
                          .look_at = v.look_at,
                          .yaw_deg = v.yaw_deg,
                          .gimbal_pitch_deg = v.gimbal_pitch_deg,
                          .cluster = target_cluster[v.target]});
  }
  plan.report = {
      {"target", o.target_all                   ? "all"
                 : o.deficiency.require_covered ? "uncovered"
                                                : "deficient"},
      {"method", o.selection.method == ViewSelectionMethod::kThesis ? "thesis" : "coverage"},
      {"distance_m", camera.DistanceForGsd(o.target_gsd_m_per_px)},
      {"surface", classes},
      {"outside_roi", {{"targets", outside_roi_targets}, {"area_m2", result.outside_roi_area_m2}}},
      {"piece_m", piece_m},
      {"look_at_pieces", view_targets.size()},
      {"clusters", cluster_json},
      {"noise_points", clusters.num_noise},
      {"candidates", candidates.size()},
      {"rejected",
       {{"line_of_sight", cone_stats.rejected_line_of_sight},
        {"clearance", cone_stats.rejected_clearance},
        {"roi", cone_stats.rejected_roi},
        {"pitch", cone_stats.rejected_pitch},
        {"not_flyable", result.rejected_not_flyable}}},
      {"widened_targets", result.widened_targets},
      {"merged_candidates", result.merged_candidates},
      {"normals_flipped", result.normals_flipped},
      {"normals_unoriented", result.normals_unoriented},
      {"distance_factors", o.distance_factors},
      {"selection", SelectionJson(selection)},
      {"unseen_targets", unseen},
  };
  for (size_t i = 0; i < targets.size(); ++i) {
    result.inspection.positions.push_back(targets[i].position);
    result.inspection.colors.push_back(ClusterColor(clusters.labels[i]));
  }
  for (const int chosen : selection.chosen) {
    result.inspection.positions.push_back(candidates[chosen].position);
    result.inspection.colors.push_back(Eigen::Vector3f::Ones());
  }
  return result;
}

}  // namespace scanplan
