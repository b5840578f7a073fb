#include "scanplan/eval/coverage.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <numbers>
#include <utility>

#include "scanplan/geometry/fibonacci.h"
#include "scanplan/geometry/point_kd_tree.h"
#include "scanplan/util/check.h"

namespace scanplan {
namespace {

constexpr double kDegToRad = std::numbers::pi / 180.0;

// A view with what the per-sample loop needs precomputed.
struct PreparedView {
  const Camera* camera = nullptr;
  Rigid3d cam_from_world;  // rotation normalised
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  double max_range_m = 0.0;  // farthest range at which the GSD is within tolerance
};

bool IsFinite(const Eigen::Vector3d& v) { return v.allFinite(); }

StatusOr<std::vector<PreparedView>> PrepareViews(std::span<const CoverageView> views,
                                                 const CoverageOptions& options) {
  std::vector<PreparedView> prepared;
  prepared.reserve(views.size());
  const double max_gsd = options.target_gsd_m_per_px * options.gsd_tolerance;
  for (size_t i = 0; i < views.size(); ++i) {
    const CoverageView& view = views[i];
    if (Status valid = view.camera.Validate(); !valid.ok()) {
      return InvalidArgumentError(fmt::format("view {}: {}", i, valid.message()));
    }
    const Eigen::Quaterniond& q = view.cam_from_world.rotation;
    if (!q.coeffs().allFinite() || !IsFinite(view.cam_from_world.translation)) {
      return InvalidArgumentError(
          fmt::format("view {}: the pose (cam_from_world) has a non-finite value", i));
    }
    if (!(q.norm() > 1e-9)) {
      return InvalidArgumentError(fmt::format(
          "view {}: the pose's rotation quaternion is zero; give a unit quaternion", i));
    }
    PreparedView p{.camera = &view.camera,
                   .cam_from_world = {.rotation = q.normalized(),
                                      .translation = view.cam_from_world.translation}};
    p.centre = CameraCenter(p.cam_from_world);
    p.max_range_m = view.camera.DistanceForGsd(max_gsd);
    prepared.push_back(p);
  }
  return prepared;
}

// The coverable test of one sample (see the header): the first cap
// direction whose camera position is high enough, sees the lifted sample
// and keeps the clearance. Cheapest test first; the ray before the
// closest-point query, which costs more.
bool CoverableByTest(const SurfaceSample& sample, const Eigen::Vector3d& lifted,
                     std::span<const Eigen::Vector3d> cap_about_z, double distance_m,
                     double floor_z, double clearance_m, const RayCaster& caster,
                     const PointPredicate& allowed) {
  const Eigen::Quaterniond z_to_normal =
      Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), sample.normal);
  for (const Eigen::Vector3d& direction_about_z : cap_about_z) {
    const Eigen::Vector3d position =
        sample.position + distance_m * (z_to_normal * direction_about_z);
    if (!(position.z() >= floor_z)) continue;
    if (!caster.SegmentClear(position, lifted)) continue;
    if (clearance_m > 0.0 && caster.ClosestPoint(position, clearance_m).found) continue;
    if (allowed && !allowed(position)) continue;
    return true;
  }
  return false;
}

}  // namespace

Status CoverageOptions::Check() const {
  if (!(target_gsd_m_per_px > 0.0) || !std::isfinite(target_gsd_m_per_px)) {
    return InvalidArgumentError(fmt::format(
        "CoverageOptions::target_gsd_m_per_px = {} must be > 0 and finite (metres per pixel)",
        target_gsd_m_per_px));
  }
  if (!(gsd_tolerance >= 1.0) || !std::isfinite(gsd_tolerance)) {
    return InvalidArgumentError(
        fmt::format("CoverageOptions::gsd_tolerance = {} must be >= 1 and finite", gsd_tolerance));
  }
  if (!(max_incidence_deg > 0.0 && max_incidence_deg <= 90.0)) {
    return InvalidArgumentError(fmt::format(
        "CoverageOptions::max_incidence_deg = {} must be in (0, 90] degrees", max_incidence_deg));
  }
  if (!(min_triangulation_angle_deg >= 0.0 && min_triangulation_angle_deg <= 90.0)) {
    return InvalidArgumentError(fmt::format(
        "CoverageOptions::min_triangulation_angle_deg = {} must be in [0, 90] degrees; 3-5 is "
        "usual",
        min_triangulation_angle_deg));
  }
  if (Status sampling_status = sampling.Check(); !sampling_status.ok()) {
    return InvalidArgumentError("CoverageOptions::sampling: " + sampling_status.message());
  }
  if (!(clearance_m >= 0.0) || !std::isfinite(clearance_m)) {
    return InvalidArgumentError(
        fmt::format("CoverageOptions::clearance_m = {} must be >= 0 and finite", clearance_m));
  }
  if (std::isnan(min_height_m) || min_height_m == std::numeric_limits<double>::infinity()) {
    return InvalidArgumentError(fmt::format(
        "CoverageOptions::min_height_m = {} must be a number below +inf (-inf = no limit)",
        min_height_m));
  }
  if (num_coverable_directions < 1 || num_coverable_directions > 10000) {
    return InvalidArgumentError(
        fmt::format("CoverageOptions::num_coverable_directions = {} must be in [1, 10000]",
                    num_coverable_directions));
  }
  if (!(coverable_distance_m >= 0.0) || !std::isfinite(coverable_distance_m)) {
    return InvalidArgumentError(fmt::format(
        "CoverageOptions::coverable_distance_m = {} must be >= 0 and finite (0 = the distance "
        "of the target GSD)",
        coverable_distance_m));
  }
  return OkStatus();
}

const char* CoverageLabelName(CoverageLabel label) {
  switch (label) {
    case CoverageLabel::kUncoverable:
      return "uncoverable";
    case CoverageLabel::kUnseen:
      return "unseen";
    case CoverageLabel::kSeen:
      return "seen";
    case CoverageLabel::kCovered:
      return "covered";
  }
  return "unknown";
}

StatusOr<std::vector<CoverageView>> CoverageViewsFromModel(const ColmapModel& model) {
  std::vector<CoverageView> views;
  views.reserve(model.images.size());
  for (const auto& [id, image] : model.images) {
    const Camera* camera = model.FindCamera(image.camera_id);
    if (camera == nullptr) {
      return InvalidArgumentError(fmt::format("image {} ({}): camera {} is not in the model", id,
                                              image.name, image.camera_id));
    }
    views.push_back(CoverageView{.camera = *camera, .cam_from_world = image.cam_from_world});
  }
  return views;
}

StatusOr<std::vector<CoverageView>> CoverageViewsFromMission(const Mission& mission,
                                                             const Camera& camera) {
  RETURN_IF_ERROR(camera.Validate().WithContext("CoverageViewsFromMission: camera"));
  std::vector<CoverageView> views;
  for (const Flight& flight : mission.flights) {
    for (const Waypoint& waypoint : flight.waypoints) {
      if (waypoint.capture) {
        views.push_back(CoverageView{.camera = camera, .cam_from_world = waypoint.CamFromWorld()});
      }
    }
  }
  return views;
}

StatusOr<CoverageResult> ComputeCoverage(const TriangleMesh& mesh,
                                         std::span<const CoverageView> views,
                                         const CoverageOptions& options) {
  RETURN_IF_ERROR(options.Check());
  ASSIGN_OR_RETURN(std::unique_ptr<RayCaster> caster, RayCaster::Build(mesh));
  return ComputeCoverage(mesh, *caster, views, options);
}

StatusOr<CoverageResult> ComputeCoverage(const TriangleMesh& mesh, const RayCaster& caster,
                                         std::span<const CoverageView> views,
                                         const CoverageOptions& options,
                                         const PointPredicate& allowed) {
  RETURN_IF_ERROR(options.Check());
  RETURN_IF_ERROR(mesh.Validate());
  const double total_area = mesh.SurfaceArea();
  if (mesh.triangles.empty() || !(total_area > 0.0)) {
    return InvalidArgumentError(
        "ComputeCoverage: mesh has no surface to sample (no triangle with area); give the "
        "ground-truth mesh");
  }
  if (views.empty()) {
    return InvalidArgumentError(
        "ComputeCoverage: no views; give at least one camera with a pose (a COLMAP model with "
        "registered images)");
  }
  ASSIGN_OR_RETURN(std::vector<PreparedView> prepared, PrepareViews(views, options));

  CoverageResult result;
  result.samples = SampleSurface(mesh, options.sampling);
  const int64_t n = static_cast<int64_t>(result.samples.size());
  result.num_samples = n;
  result.total_area_m2 = total_area;
  result.sample_area_m2 = n > 0 ? total_area / static_cast<double>(n) : 0.0;
  result.labels.assign(n, CoverageLabel::kUncoverable);
  result.views_seeing.assign(n, 0);
  result.single_view.assign(n, 0);
  std::vector<uint8_t> coverable_only_by_views(n, 0);

  // Candidate views of a sample: centres within the largest GSD range.
  std::vector<Eigen::Vector3d> centres;
  double search_radius = 0.0;
  for (const PreparedView& view : prepared) {
    centres.push_back(view.centre);
    search_radius = std::max(search_radius, view.max_range_m);
  }
  const Vector3dCloud cloud{.points = &centres};
  PointKdTree tree(3, cloud, nanoflann::KDTreeSingleIndexAdaptorParams(kPointKdTreeLeafSize));
  // nanoflann's radius is squared and exclusive: widen it a little.
  const double search_radius2 = search_radius * search_radius * (1.0 + 1e-9) + 1e-12;

  const double cos_max_incidence = std::cos(options.max_incidence_deg * kDegToRad);
  const double cos_min_triangulation = std::cos(options.min_triangulation_angle_deg * kDegToRad);
  const double lift = caster.surface_epsilon_m();
  const double coverable_distance =
      options.coverable_distance_m > 0.0
          ? options.coverable_distance_m
          : views.front().camera.DistanceForGsd(options.target_gsd_m_per_px);
  result.coverable_distance_m = coverable_distance;
  const double floor_z = std::max(options.min_height_m, mesh.BoundingBox().min().z());
  const std::vector<Eigen::Vector3d> cap =
      FibonacciCap(Eigen::Vector3d::UnitZ(), options.max_incidence_deg * kDegToRad,
                   options.num_coverable_directions);

#pragma omp parallel
  {
    std::vector<std::pair<uint32_t, double>> near;
    std::vector<uint32_t> candidates;
    std::vector<Eigen::Vector3d> directions;  // unit, sample -> camera, of the views that see it
#pragma omp for schedule(dynamic, 256)
    for (int64_t i = 0; i < n; ++i) {
      const SurfaceSample& sample = result.samples[i];
      const Eigen::Vector3d& normal = sample.normal;
      const Eigen::Vector3d lifted = sample.position + lift * normal;
      near.clear();
      tree.radiusSearch(sample.position.data(), search_radius2, near,
                        nanoflann::SearchParams(32, 0.0f, false));
      candidates.clear();
      for (const auto& item : near) candidates.push_back(item.first);
      std::sort(candidates.begin(), candidates.end());
      directions.clear();
      bool single_view = false;
      for (const uint32_t v : candidates) {
        const PreparedView& view = prepared[v];
        const Eigen::Vector3d to_camera = view.centre - sample.position;
        const double range = to_camera.norm();
        if (!(range <= view.max_range_m)) continue;
        const Eigen::Vector3d point_in_cam = view.cam_from_world * sample.position;
        if (!(point_in_cam.z() > 0.0)) continue;
        if (!view.camera->InImage(view.camera->ImgFromCam(point_in_cam))) continue;
        single_view = true;  // inside the frustum and the GSD range
        if (to_camera.dot(normal) < cos_max_incidence * range) continue;
        if (!caster.SegmentClear(view.centre, lifted)) continue;
        directions.push_back(to_camera / range);
      }
      bool covered = false;
      for (size_t a = 0; a < directions.size() && !covered; ++a) {
        for (size_t b = a + 1; b < directions.size(); ++b) {
          if (directions[a].dot(directions[b]) <= cos_min_triangulation) {
            covered = true;
            break;
          }
        }
      }
      result.views_seeing[i] = static_cast<int>(directions.size());
      result.single_view[i] = single_view ? 1 : 0;
      if (covered) {
        result.labels[i] = CoverageLabel::kCovered;
      } else if (!directions.empty()) {
        result.labels[i] = CoverageLabel::kSeen;
      } else if (CoverableByTest(sample, lifted, cap, coverable_distance, floor_z,
                                 options.clearance_m, caster, allowed)) {
        result.labels[i] = CoverageLabel::kUnseen;
      } else {
        result.labels[i] = CoverageLabel::kUncoverable;
      }
      // A seen sample that the test would reject still counts as coverable:
      // the view proves it (counted below, only for the seen ones).
      if (!directions.empty() && !CoverableByTest(sample, lifted, cap, coverable_distance, floor_z,
                                                  options.clearance_m, caster, allowed)) {
        coverable_only_by_views[i] = 1;
      }
    }
  }

  for (int64_t i = 0; i < n; ++i) {
    const CoverageLabel label = result.labels[i];
    const bool coverable = label != CoverageLabel::kUncoverable;
    result.num_coverable += coverable ? 1 : 0;
    result.num_seen += (label == CoverageLabel::kSeen || label == CoverageLabel::kCovered) ? 1 : 0;
    result.num_covered += label == CoverageLabel::kCovered ? 1 : 0;
    result.num_single_view += result.single_view[i];
    result.num_single_view_coverable += (coverable && result.single_view[i]) ? 1 : 0;
    result.num_coverable_only_by_views += coverable_only_by_views[i];
  }
  const auto fraction = [](int64_t part, int64_t whole) {
    return whole > 0 ? static_cast<double>(part) / static_cast<double>(whole) : 0.0;
  };
  result.coverable_area_m2 = static_cast<double>(result.num_coverable) * result.sample_area_m2;
  result.covered_area_m2 = static_cast<double>(result.num_covered) * result.sample_area_m2;
  result.covered_of_coverable = fraction(result.num_covered, result.num_coverable);
  result.covered_of_total = fraction(result.num_covered, result.num_samples);
  result.single_view_of_coverable =
      fraction(result.num_single_view_coverable, result.num_coverable);
  result.seen_of_coverable = fraction(result.num_seen, result.num_coverable);
  return result;
}

std::vector<MaterialCoverage> CoverageByMaterial(const CoverageResult& result,
                                                 const TriangleMesh& mesh) {
  std::vector<MaterialCoverage> by_index(std::max<size_t>(mesh.materials.size(), 1));
  for (size_t i = 0; i < result.samples.size(); ++i) {
    const int t = result.samples[i].triangle;
    SCANPLAN_CHECK(t >= 0 && static_cast<size_t>(t) < mesh.triangles.size())
        << "sample " << i << " names triangle " << t << " of " << mesh.triangles.size()
        << ": the result is of another mesh";
    const int material =
        mesh.triangle_materials.empty() ? 0 : mesh.triangle_materials[static_cast<size_t>(t)];
    SCANPLAN_CHECK(material >= 0) << "triangle " << t << " has material " << material;
    const auto m = static_cast<size_t>(material);
    if (m >= by_index.size()) by_index.resize(m + 1);
    MaterialCoverage& row = by_index[m];
    ++row.num_samples;
    const CoverageLabel label = result.labels[i];
    row.num_coverable += label != CoverageLabel::kUncoverable;
    row.num_covered += label == CoverageLabel::kCovered;
  }
  std::vector<MaterialCoverage> rows;
  for (size_t m = 0; m < by_index.size(); ++m) {
    MaterialCoverage row = by_index[m];
    if (row.num_samples == 0) continue;
    row.material = m < mesh.materials.size() && !mesh.materials[m].name.empty()
                       ? mesh.materials[m].name
                       : fmt::format("material {}", m);
    row.coverable_area_m2 = static_cast<double>(row.num_coverable) * result.sample_area_m2;
    row.covered_area_m2 = static_cast<double>(row.num_covered) * result.sample_area_m2;
    row.covered_of_coverable = row.num_coverable > 0 ? static_cast<double>(row.num_covered) /
                                                           static_cast<double>(row.num_coverable)
                                                     : 0.0;
    rows.push_back(std::move(row));
  }
  return rows;
}

}  // namespace scanplan
