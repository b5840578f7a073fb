#include "scanplan/pipeline/scan_loop.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <system_error>
#include <utility>
#include <vector>

#include "scanplan/analysis/point_edges.h"
#include "scanplan/eval/coverage.h"
#include "scanplan/eval/eval_json.h"
#include "scanplan/eval/recon_metrics.h"
#include "scanplan/flight/flight_time.h"
#include "scanplan/geometry/drone_pose.h"
#include "scanplan/geometry/primitives.h"
#include "scanplan/geometry/raycaster.h"
#include "scanplan/io/colmap_model.h"
#include "scanplan/io/file_util.h"
#include "scanplan/io/json_fields.h"
#include "scanplan/io/mesh_io.h"
#include "scanplan/io/mission.h"
#include "scanplan/mission/mission_time.h"
#include "scanplan/mission/structure_scan.h"
#include "scanplan/mission/view_mission.h"
#include "scanplan/pipeline/scan_report.h"
#include "scanplan/recon/ray_free_space.h"
#include "scanplan/recon/reconstruct.h"
#include "scanplan/sim/flight_check.h"
#include "scanplan/sim/fly.h"
#include "scanplan/sim/renderer.h"
#include "scanplan/util/check.h"
#include "scanplan/util/log.h"
#include "scanplan/util/timer.h"
#include "scanplan/viewpoints/plan_views.h"

namespace scanplan {
namespace {

namespace fs = std::filesystem;
using nlohmann::ordered_json;

constexpr std::string_view kScanFormat = "scanplan-scan";

// Where a view may be (not an option): inside the flight region, the ROI
// grown by the planner's margin; and the view options that are not the
// defaults (so folders started before an option existed still resume).
ordered_json ViewsFingerprint(const ScanOptions& options) {
  ordered_json views = {{"positions", "flight region"}};
  if (options.method != "thesis") {
    // Folders planned with the per-cluster pairs are refused, not mixed.
    views["selection"] = "global, gain per second";
  }
  if (options.uncovered_targets && options.method != "thesis") {
    views["targets"] = "large or not covered";
  }
  if (options.practical_angle_deg != CameraConeOptions{}.practical_angle_deg) {
    views["practical_angle_deg"] = options.practical_angle_deg;
  }
  if (options.min_view_gain != ViewSelectionOptions{}.min_gain_footprint_fraction) {
    views["min_view_gain"] = options.min_view_gain;
  }
  if (options.hypothesis_weight != PlanViewsOptions{}.hypothesis_weight) {
    views["hypothesis_weight"] = options.hypothesis_weight;
  }
  // Always written when on: folders started before it existed planned
  // without it, and are refused rather than mixed.
  if (options.EffectiveWideAngleDeg() > options.practical_angle_deg) {
    views["wide_angle_deg"] = options.wide_angle_deg;
  }
  return views;
}

// What a work folder was started with: a folder is resumed only with the
// same (max_iterations may grow).
ordered_json Fingerprint(const ScanOptions& options) {
  std::error_code error;
  const uintmax_t scene_bytes = fs::file_size(options.scene, error);
  ordered_json roi = ordered_json::array();
  for (const Eigen::Vector2d& v : options.roi.vertices) roi.push_back({v.x(), v.y()});
  return ordered_json{
      {"format", kScanFormat},
      {"version", 1},
      {"scene", fs::absolute(options.scene).lexically_normal().string()},
      {"scene_bytes", error ? 0 : scene_bytes},
      {"roi", roi},
      {"home", Vec3Json(options.home)},
      {"camera", CameraToJson(options.camera)},
      {"survey", SurveyOptionsJson(options.survey)},
      {"target_gsd_m_per_px", options.target_gsd_m_per_px},
      {"clearance_m", options.clearance_m},
      {"point_margin_m", options.point_margin_m},
      {"edge_extension_m", options.edge_extension_m},
      {"point_rise_m", options.point_rise_m},
      {"method", options.method},
      {"max_flight_time_s", options.max_flight_time_s},
      {"coverage_spacing_m", options.coverage_spacing_m},
      {"coverage_of", "ground truth inside the ROI, coverable from positions a flight reaches"},
      {"views", ViewsFingerprint(options)},
      {"free_space",
       {{"resolution_m", options.free_space.resolution_m},
        {"stop_short_m", options.free_space.stop_short_m},
        {"closing_cells", options.free_space.closing_cells},
        {"erosion_cells", options.free_space.erosion_cells}}},
      {"recon",
       {{"max_image_size", options.recon.max_image_size},
        {"max_num_features", options.recon.max_num_features},
        {"mode", static_cast<int>(options.recon.mode)},
        {"matching", static_cast<int>(options.recon.matching)},
        {"min_registered_fraction", options.recon.min_registered_fraction},
        {"matcher", options.recon.guided_matching
                        ? ordered_json{{"guided",
                                        {{"max_epipolar_px", options.recon.guided.max_epipolar_px},
                                         {"max_depth_m", options.recon.guided.max_depth_m},
                                         {"max_ratio", options.recon.guided.max_ratio},
                                         {"max_distance", options.recon.guided.max_distance},
                                         {"cross_check", options.recon.guided.cross_check}}}}
                        : ordered_json("colmap")}}},
      {"seed", options.seed},
  };
}

Status CheckOrWriteFingerprint(const ScanOptions& options, const fs::path& work) {
  const fs::path path = work / "scan.json";
  const ordered_json mine = Fingerprint(options);
  if (fs::exists(path)) {
    ASSIGN_OR_RETURN(const std::string text, ReadTextFile(path, "scan state"));
    ordered_json theirs;
    try {
      theirs = ordered_json::parse(text);
    } catch (const ordered_json::parse_error& e) {
      return DataLossError(fmt::format("{}: not valid JSON: {}", path.string(), e.what()));
    }
    for (const auto& [key, value] : mine.items()) {
      if (!theirs.contains(key) || theirs.at(key) != value) {
        return FailedPreconditionError(fmt::format(
            "{}: this work folder was started with {} = {}, not {}; refusing to mix two scans "
            "(use another --out, or the same options)",
            path.string(), key, theirs.contains(key) ? theirs.at(key).dump() : "nothing",
            value.dump()));
      }
    }
    return OkStatus();
  }
  return WriteFileAtomically(path, mine.dump(2) + "\n");
}

// Copies the flight's photos into the shared photo folder (skipping those
// already there: a resumed copy).
Status CollectPhotos(const fs::path& flight_dir, const ColmapModel& flight_poses,
                     const fs::path& photos_dir) {
  std::error_code error;
  fs::create_directories(photos_dir, error);
  if (error) {
    return InternalError(
        fmt::format("{}: cannot create: {}", photos_dir.string(), error.message()));
  }
  for (const auto& [id, image] : flight_poses.images) {
    const fs::path to = photos_dir / image.name;
    if (fs::exists(to)) continue;
    const fs::path tmp = photos_dir / (image.name + ".part");
    fs::copy_file(flight_dir / "images" / image.name, tmp, fs::copy_options::overwrite_existing,
                  error);
    if (!error) fs::rename(tmp, to, error);
    if (error) {
      return InternalError(fmt::format("copying {} to {}: {}",
                                       (flight_dir / "images" / image.name).string(), to.string(),
                                       error.message()));
    }
  }
  return OkStatus();
}

// Appends `flight`'s images (with their cameras) to `all`, renumbered.
Status AppendPoses(const ColmapModel& flight, ColmapModel& all) {
  for (const auto& [camera_id, camera] : flight.cameras) {
    uint32_t id = 0;
    for (const auto& [existing_id, existing] : all.cameras) {
      if (existing.model == camera.model && existing.width == camera.width &&
          existing.height == camera.height && existing.params == camera.params) {
        id = existing_id;
      }
    }
    if (id == 0) {
      id = static_cast<uint32_t>(all.cameras.size() + 1);
      RETURN_IF_ERROR(all.AddCamera(id, camera));
    }
    for (const auto& [image_id, image] : flight.images) {
      if (image.camera_id != camera_id) continue;
      ColmapImage copy = image;
      copy.image_id = static_cast<uint32_t>(all.images.size() + 1);
      copy.camera_id = id;
      copy.points2d.clear();
      RETURN_IF_ERROR(all.AddImage(std::move(copy)));
    }
  }
  return OkStatus();
}

// The flights' ceiling, ENU metres.
constexpr double kFlightCeilingM = 120.0;

// Where the drone waits over home before and after each flight.
Eigen::Vector3d ScanHover(const ScanOptions& options) {
  return options.home + Eigen::Vector3d(0, 0, options.clearance_m + 1.0);
}

// How far the flight region reaches past the ROI: two clearances and 5 m.
double FlightMargin(const ScanOptions& options) { return 2.0 * options.clearance_m + 5.0; }

}  // namespace

fs::path ScanIterationDir(const fs::path& work, int iteration) {
  return work / fmt::format("iter_{:02d}", iteration);
}

TriangleMesh ScanTruthInRoi(const TriangleMesh& scene, const Polygon2d& roi) {
  TriangleMesh part = scene;
  part.triangles.clear();
  part.triangle_materials.clear();
  for (size_t t = 0; t < scene.triangles.size(); ++t) {
    const Eigen::Vector3i& f = scene.triangles[t];
    const Eigen::Vector3d centroid =
        (scene.positions[f[0]] + scene.positions[f[1]] + scene.positions[f[2]]) / 3.0;
    if (!Contains(roi, centroid.head<2>())) continue;
    part.triangles.push_back(f);
    if (!scene.triangle_materials.empty()) {
      part.triangle_materials.push_back(scene.triangle_materials[t]);
    }
  }
  return part;
}

TriangleMesh ScanPlanningObstacles(const TriangleMesh& preview, const ColmapModel& model,
                                   const PlanningObstacleOptions& options) {
  TriangleMesh obstacles;
  obstacles.positions = preview.positions;
  obstacles.triangles = preview.triangles;
  if (options.point_margin_m > 0.0) {
    std::vector<Eigen::Vector3d> points;
    points.reserve(model.points3d.size());
    for (const auto& [id, point] : model.points3d) {
      if (static_cast<int>(point.track.size()) >= options.min_track_length) {
        points.push_back(point.xyz);
      }
    }
    // Octahedra whose column (centre to centre + rise) reaches over home's
    // height inside the take-off column are left out.
    const auto in_column = [&options](const Eigen::Vector3d& centre, double rise) {
      return options.clear_column && centre.z() + rise > options.clear_column->z() &&
             (centre - *options.clear_column).head<2>().norm() < options.column_radius_m;
    };
    PointEdges found;
    if (options.edge_extension_m > 0.0 || options.rise_m > 0.0) {
      // The points are finite (a model's) and the options the defaults, so
      // this cannot fail.
      StatusOr<PointEdges> edges = FindPointEdges(points);
      SCANPLAN_CHECK(edges.ok()) << edges.status().ToString();
      found = std::move(*edges);
    }
    std::vector<bool> is_top(points.size(), false);
    if (options.rise_m > 0.0) {
      for (const size_t i : found.tops) is_top[i] = true;
    }
    std::vector<Eigen::Vector3d> tops;
    std::vector<Eigen::Vector3d> rest;
    for (size_t i = 0; i < points.size(); ++i) {
      if (is_top[i]) {
        if (!in_column(points[i], options.rise_m)) tops.push_back(points[i]);
      } else if (!in_column(points[i], 0.0)) {
        rest.push_back(points[i]);
      }
    }
    const size_t num_rest = rest.size();
    if (options.edge_extension_m > 0.0) {
      // One octahedron every point_margin_m, at most 8 per edge point (a
      // tiny margin would otherwise make millions).
      const int steps = std::clamp(
          static_cast<int>(std::ceil(options.edge_extension_m / options.point_margin_m - 1e-9)), 1,
          8);
      const double step = options.edge_extension_m / steps;
      for (const PointEdge& edge : found.edges) {
        for (int k = 1; k <= steps; ++k) {
          const Eigen::Vector3d centre = points[edge.index] + (k * step) * edge.outward;
          if (!in_column(centre, 0.0)) rest.push_back(centre);
        }
      }
    }
    LogDebug("planning obstacles: {} points, {} tops risen {} m, {} edges grown {} octahedra",
             points.size(), tops.size(), options.rise_m, found.edges.size(),
             rest.size() - num_rest);
    obstacles.Append(MakeRisingOctahedra(tops, options.point_margin_m, options.rise_m));
    obstacles.Append(MakeOctahedra(rest, options.point_margin_m));
  }
  return obstacles;
}

CoverageOptions ScanCoverageOptions(const ScanOptions& options) {
  return CoverageOptions{.target_gsd_m_per_px = options.target_gsd_m_per_px,
                         .sampling = {.density_per_m2 = 1.0 / (options.coverage_spacing_m *
                                                               options.coverage_spacing_m),
                                      .seed = options.seed},
                         .clearance_m = options.clearance_m};
}

StatusOr<FlightZone> ScanTruthZone(const ScanOptions& options, const TriangleMesh& scene,
                                   const RayCaster& caster) {
  const Eigen::Vector3d hover = ScanHover(options);
  const FlightRegion region{.roi = FlightRegionAround(options.roi, hover, FlightMargin(options)),
                            .z_min_m = std::min(scene.BoundingBox().min().z(), options.home.z()),
                            .z_max_m = kFlightCeilingM};
  return FlightZone::Build(caster, region, hover,
                           FlightZoneOptions{.clearance_m = options.clearance_m});
}

CandidatePositionTest ScanReachableTest(const FlightZone& zone) {
  return [&zone](const Eigen::Vector3d& p) { return zone.ReachableCellFor(p).has_value(); };
}

Status ScanOptions::Check() const {
  if (scene.empty()) return InvalidArgumentError("ScanOptions::scene is empty: name a scene mesh");
  RETURN_IF_ERROR(camera.Validate().WithContext("ScanOptions::camera"));
  RETURN_IF_ERROR(survey.Check());
  if (!(target_gsd_m_per_px > 0.0)) {
    return InvalidArgumentError(
        fmt::format("ScanOptions::target_gsd_m_per_px = {} must be > 0 (metres per pixel)",
                    target_gsd_m_per_px));
  }
  if (!(clearance_m > 0.0)) {
    return InvalidArgumentError(
        fmt::format("ScanOptions::clearance_m = {} must be > 0 (metres)", clearance_m));
  }
  if (!(min_view_gain >= 0.0 && min_view_gain <= 1000.0)) {
    return InvalidArgumentError(fmt::format(
        "ScanOptions::min_view_gain = {} must be in [0, 1000] (a fraction of a photo's footprint)",
        min_view_gain));
  }
  if (!(hypothesis_weight >= 0.0 && hypothesis_weight <= 10.0)) {
    return InvalidArgumentError(fmt::format(
        "ScanOptions::hypothesis_weight = {} must be in [0, 10] (0 = off)", hypothesis_weight));
  }
  if (!(practical_angle_deg > 0.0 && practical_angle_deg < 90.0)) {
    return InvalidArgumentError(fmt::format(
        "ScanOptions::practical_angle_deg = {} must be in (0, 90) (degrees)", practical_angle_deg));
  }
  if (!(wide_angle_deg > 0.0 && wide_angle_deg < 90.0)) {
    return InvalidArgumentError(fmt::format(
        "ScanOptions::wide_angle_deg = {} must be in (0, 90) (degrees)", wide_angle_deg));
  }
  if (!(point_margin_m >= 0.0) || !std::isfinite(point_margin_m)) {
    return InvalidArgumentError(
        fmt::format("ScanOptions::point_margin_m = {} must be >= 0 (metres)", point_margin_m));
  }
  if (!(edge_extension_m >= 0.0) || !std::isfinite(edge_extension_m)) {
    return InvalidArgumentError(
        fmt::format("ScanOptions::edge_extension_m = {} must be >= 0 (metres)", edge_extension_m));
  }
  if (!(point_rise_m >= 0.0) || !std::isfinite(point_rise_m)) {
    return InvalidArgumentError(
        fmt::format("ScanOptions::point_rise_m = {} must be >= 0 (metres)", point_rise_m));
  }
  if (max_iterations < 0 || max_iterations > 100) {
    return InvalidArgumentError(
        fmt::format("ScanOptions::max_iterations = {} must be in [0, 100]", max_iterations));
  }
  if (method != "default" && method != "thesis") {
    return InvalidArgumentError(
        fmt::format("ScanOptions::method = \"{}\" must be \"default\" or \"thesis\"", method));
  }
  if (!(max_flight_time_s > 0.0)) {
    return InvalidArgumentError(fmt::format(
        "ScanOptions::max_flight_time_s = {} must be > 0 (seconds)", max_flight_time_s));
  }
  if (!(target_coverage > 0.0 && target_coverage <= 1.0)) {
    return InvalidArgumentError(fmt::format(
        "ScanOptions::target_coverage = {} must be in (0, 1] (a fraction)", target_coverage));
  }
  if (!(min_coverage_gain >= 0.0 && min_coverage_gain < 1.0)) {
    return InvalidArgumentError(fmt::format(
        "ScanOptions::min_coverage_gain = {} must be in [0, 1) (a fraction)", min_coverage_gain));
  }
  if (!(coverage_spacing_m > 0.0) || !std::isfinite(coverage_spacing_m)) {
    return InvalidArgumentError(fmt::format(
        "ScanOptions::coverage_spacing_m = {} must be > 0 (metres)", coverage_spacing_m));
  }
  RETURN_IF_ERROR(free_space.Check().WithContext("ScanOptions::free_space"));
  return recon.Check().WithContext("ScanOptions::recon");
}

namespace {

// The structure of a scene: vertices this far above its lowest point (the
// ground) are what the ROI must contain.
constexpr double kStructureHeightM = 0.5;

// The ROI must hold some of the scene's structure, and home's take-off
// column (vertically up to the survey altitude) must be free.
Status CheckSceneSetup(const ScanOptions& options, const TriangleMesh& scene,
                       const RayCaster& caster, double survey_height_m) {
  const Eigen::AlignedBox3d box = scene.BoundingBox();
  bool any_inside = false;
  for (const Eigen::Vector3d& v : scene.positions) {
    if (v.z() > box.min().z() + kStructureHeightM && Contains(options.roi, v.head<2>())) {
      any_inside = true;
      break;
    }
  }
  if (!any_inside) {
    return InvalidArgumentError(fmt::format(
        "ROI does not contain the scene: none of {}'s structure (vertices more than {:g} m above "
        "its lowest point) is inside it; the scene spans x [{:.1f}, {:.1f}], y [{:.1f}, {:.1f}]",
        options.scene.string(), kStructureHeightM, box.min().x(), box.max().x(), box.min().y(),
        box.max().y()));
  }
  const Eigen::Vector3d& home = options.home;
  const double climb = std::max(survey_height_m, home.z() + options.clearance_m + 1.0) - home.z();
  // A ray from just above home upwards: the climb to the survey height.
  constexpr double kLiftM = 0.05;
  const RayHit hit = caster.Intersect(home, Eigen::Vector3d::UnitZ(), kLiftM, climb);
  // The planner counts the column within 1 m of the climb as known free
  // (the survey flew it), so the climb must keep 1 m plus the simulator's
  // 1 m check from everything once off the ground.
  constexpr double kColumnClearanceM = 2.0;
  // (Half a metre higher than that: the ground under home is exactly 2 m off.)
  const Eigen::Vector3d off_ground = home + Eigen::Vector3d(0, 0, kColumnClearanceM + 0.5);
  const Eigen::Vector3d top =
      home + Eigen::Vector3d(0, 0, std::max(climb, kColumnClearanceM + 0.5));
  if (!hit.hit && !caster.SegmentKeepsClearance(off_ground, top, kColumnClearanceM)) {
    return InvalidArgumentError(fmt::format(
        "home ({:.2f}, {:.2f}, {:.2f}) is too close to the scene's geometry: the vertical climb "
        "from {:.1f} m to {:.1f} m must keep {:g} m from {}; give a --home on open ground",
        home.x(), home.y(), home.z(), off_ground.z(), top.z(), kColumnClearanceM,
        options.scene.string()));
  }
  if (hit.hit) {
    return InvalidArgumentError(fmt::format(
        "home ({:.2f}, {:.2f}, {:.2f}) is under or inside the scene's geometry: {} has a surface "
        "{:.2f} m above it, and the drone takes off vertically from home to {:.1f} m; give a "
        "--home on open ground",
        home.x(), home.y(), home.z(), options.scene.string(), hit.distance, home.z() + climb));
  }
  return OkStatus();
}

// Whether `flight_dir` holds a finished flight of `mission`: its report and
// a readable model of true poses with one image per capture. FlyMission
// writes the report before rendering and the model last, file by file, so a
// kill in between leaves something this rejects (the flight is then flown
// again, overwriting it).
bool FlightDone(const fs::path& flight_dir, const Mission& mission) {
  if (!fs::exists(flight_dir / "flight_report.json")) return false;
  const StatusOr<ColmapModel> model = ReadColmapModel(flight_dir / "sparse");
  return model.ok() && model->images.size() == mission.NumCaptures();
}

// Reads a JSON file written by this loop.
StatusOr<ordered_json> ReadJson(const fs::path& path, std::string_view what) {
  ASSIGN_OR_RETURN(const std::string text, ReadTextFile(path, what));
  try {
    return ordered_json::parse(text);
  } catch (const ordered_json::parse_error& e) {
    return DataLossError(fmt::format("{}: not valid JSON: {}", path.string(), e.what()));
  }
}

// The typed figures of an iteration's report.json.
StatusOr<ScanIteration> ParseIteration(ordered_json json, const fs::path& path) {
  ScanIteration it;
  const std::string source = path.string();
  {
    FieldReader r(json, "", source);
    static const ordered_json kEmpty = ordered_json::object();
    auto sub = [&](const char* key) -> const ordered_json& {
      return r.Has(key) ? r.Child(key) : kEmpty;
    };
    it.iteration = r.Int("iteration", -2);
    it.new_photos = r.Int("new_photos", -1);
    it.total_photos = r.Int("total_photos", -1);
    FieldReader flight(sub("flight"), r.Path("flight"), source);
    it.flights = flight.Int("flights", -1);
    it.length_m = flight.Number("length_m");
    it.time_s = flight.Number("time_s");
    // null: a mission without segments (no distance to report).
    it.min_clearance_m = flight.Number("min_clearance_m", std::numeric_limits<double>::quiet_NaN());
    FieldReader coverage(sub("coverage"), r.Path("coverage"), source);
    it.covered_of_coverable = coverage.Number("covered_of_coverable");
    it.covered_area_m2 = coverage.Number("covered_area_m2");
    it.coverable_area_m2 = coverage.Number("coverable_area_m2");
    it.single_view_of_coverable = coverage.Number("single_view_of_coverable");
    it.seen_of_coverable = coverage.Number("seen_of_coverable");
    // Absent or null: not planned by views (the survey, a baseline) or an
    // older file.
    it.predicted_covered_of_coverable = std::numeric_limits<double>::quiet_NaN();
    if (json.contains("predicted") && json.at("predicted").is_object()) {
      FieldReader predicted(r.Child("predicted"), r.Path("predicted"), source);
      it.predicted_covered_of_coverable =
          predicted.Number("covered_of_coverable", std::numeric_limits<double>::quiet_NaN());
      RETURN_IF_ERROR(predicted.status());
    }
    if (json.contains("unseen_targets") && json.at("unseen_targets").is_object()) {
      FieldReader unseen(r.Child("unseen_targets"), r.Path("unseen_targets"), source);
      it.unseen_targets = unseen.Int("targets", 0);
      it.unseen_area_m2 = unseen.Number("area_m2", 0.0);
      RETURN_IF_ERROR(unseen.status());
    }
    if (json.contains("efficiency") && json.at("efficiency").is_object()) {
      FieldReader efficiency(r.Child("efficiency"), r.Path("efficiency"), source);
      const double nan = std::numeric_limits<double>::quiet_NaN();
      it.efficiency = efficiency.Number("e", nan);
      it.efficiency_with_survey = efficiency.Number("e_with_survey", nan);
      it.flight_min_per_100m2 = efficiency.Number("flight_min_per_100m2", nan);
      it.colmap_s_per_photo = efficiency.Number("colmap_s_per_photo", nan);
      RETURN_IF_ERROR(efficiency.status());
    }
    // null: not reconstructed (ScanIteration::reconstructed).
    it.reconstructed = !(json.contains("model") && json.at("model").is_null());
    FieldReader model(it.reconstructed ? sub("model") : kEmpty, r.Path("model"), source);
    if (it.reconstructed) {
      const double points = model.Number("points");
      if (!(points >= 0.0 && points <= 1e15)) model.Fail(model.Path("points"), "must be a count");
      it.points = static_cast<int64_t>(points);
      it.accuracy_mean_m = model.Number("accuracy_mean_m");
      it.accuracy_median_m = model.Number("accuracy_median_m");
      it.completeness_5cm = model.Number("completeness_5cm");
      it.completeness_10cm = model.Number("completeness_10cm");
    }
    if (it.new_photos < 0 || it.total_photos < 0 || it.flights < 0) {
      r.Fail("photos and flights", "must be counts (>= 0)");
    }
    RETURN_IF_ERROR(r.status());
    RETURN_IF_ERROR(flight.status());
    RETURN_IF_ERROR(coverage.status());
    RETURN_IF_ERROR(model.status());
  }
  it.json = std::move(json);
  return it;
}

// One run of the loop over a work folder: each step is a method that skips
// itself when its output exists.
class ScanRun {
 public:
  ScanRun(const ScanOptions& options, fs::path work, const Renderer& renderer,
          double survey_height_m)
      : options_(options),
        work_(std::move(work)),
        renderer_(renderer),
        thesis_(options.method == "thesis"),
        hover_(ScanHover(options)),
        truth_in_roi_(ScanTruthInRoi(renderer.scene(), options.roi)),
        survey_height_m_(survey_height_m) {}

  StatusOr<ScanResult> Run();

 private:
  fs::path Dir(int it) const { return ScanIterationDir(work_, it); }
  // Records a step's time (0 when resumed) and calls the after_step hook.
  Status Step(int it, const char* name, bool resumed);
  // Notes the seconds of a step's stages for times.json ("NN/step/stage";
  // written with the step's own time): the planning space's setup first.
  Status RecordStages(int it, const char* step, double setup_s,
                      const std::vector<std::pair<std::string, double>>& stages);
  Status LoadTimes();

  // What planning after iteration it - 1 knows of where the drone may go:
  // its preview mesh, model, flight region and known free space. Heap
  // allocated: known_free points into free_space, caster into preview.
  struct PlanningSpace {
    TriangleMesh preview;
    std::unique_ptr<RayCaster> caster;
    ColmapModel model;
    FlightRegion region;
    std::unique_ptr<RayFreeSpace> free_space;
    KnownFreePredicate known_free;
  };
  StatusOr<std::unique_ptr<PlanningSpace>> BuildPlanningSpace(int it) const;
  // The planning space of iteration `it` and its flight zone (the views'
  // and the flight's), built once per iteration and kept for both steps.
  struct Planning {
    int iteration = -1;
    std::unique_ptr<PlanningSpace> space;
    std::optional<FlightZone> zone;
  };
  StatusOr<const Planning*> PlanningFor(int it);
  Planning planning_;
  // The flight planner's options over `space` (also the views' flight zone).
  ViewMissionOptions MissionOptions(const PlanningSpace& space) const;
  // views.json's "predicted": the coverage of `preview` in the ROI by the
  // photos of `model` and the views of `plan`, by the loop's coverage
  // options (`flyable`, when given, as the coverable test's reach).
  StatusOr<ordered_json> PredictedCoverage(const TriangleMesh& preview, const ColmapModel& model,
                                           const ViewPlan& plan,
                                           const CandidatePositionTest& flyable) const;

  Status Survey();
  // False in *any_views when view planning found nothing to photograph.
  Status Views(int it, bool* any_views);
  Status Plan(int it);
  Status Fly(int it);
  // Coverage, reconstruction and figures of the photos `poses` in `dir`
  // (an iteration's folder or a baseline's).
  Status Evaluate(int it, const fs::path& dir, const ColmapModel& poses);
  Status Recon(int it, const fs::path& dir, const ColmapModel& poses, const fs::path& photos,
               const fs::path& database);
  // `reconstructed`: whether dir/recon holds the photos' model (its
  // figures in the report; without it "model" is null). A report.json
  // written without the model is written again once there is one.
  StatusOr<ScanIteration> Report(int it, const fs::path& dir, const ColmapModel& poses,
                                 int new_photos, bool reconstructed = true);
  // The QGroundControl-like capture with as many photos (baseline_qgc/).
  Status BaselineQgc();
  // The strong baseline's sweep (baseline_pro/sweep.json;
  // ScanResult::baseline_pro_sweep).
  Status BaselinePro();
  // Its coverage with 1-4 times `budget` ring photos, from the planned poses
  // (dir/sweep.json; ScanResult::baseline_qgc_sweep).
  Status BaselineQgcSweep(const fs::path& dir, const ColmapModel& survey_poses, int budget,
                          const std::function<StatusOr<Mission>(int photos)>& plan_rings);

  const ScanOptions& options_;
  const fs::path work_;
  const Renderer& renderer_;
  const bool thesis_;
  // The drone takes off from home and climbs to a hover above it: plans and
  // flights start there.
  const Eigen::Vector3d hover_;
  const TriangleMesh truth_in_roi_;  // what coverage and completeness measure
  const double survey_height_m_;     // ENU z of the survey's flight lines
  // The coverable test's reach on the ground truth (ScanTruthZone), built
  // on first use.
  std::optional<FlightZone> truth_zone_;
  StatusOr<CandidatePositionTest> Reachable() {
    if (!truth_zone_) {
      StatusOr<FlightZone> zone =
          ScanTruthZone(options_, renderer_.scene(), renderer_.ray_caster());
      if (!zone.ok()) {
        return zone.status().WithContext(
            "the coverable test's flight zone on the ground truth (home, clearance, region)");
      }
      truth_zone_.emplace(std::move(zone).value());
    }
    return ScanReachableTest(*truth_zone_);
  }
  ScanResult result_;
  ordered_json step_times_;  // times.json: "NN/step" -> seconds
  ColmapModel all_poses_;
  Timer timer_;
};

Status ScanRun::LoadTimes() {
  // Step times persist in times.json, so a resumed run still reports the
  // seconds its earlier run spent.
  if (!step_times_.is_null()) return OkStatus();
  const fs::path path = work_ / "times.json";
  step_times_ = ordered_json::object();
  if (fs::exists(path)) {
    ASSIGN_OR_RETURN(step_times_, ReadJson(path, "step times"));
    if (!step_times_.is_object()) {
      return DataLossError(fmt::format(
          "{}: must be an object of \"NN/step\": seconds; delete it to start the times afresh",
          path.string()));
    }
  }
  return OkStatus();
}

Status ScanRun::RecordStages(int it, const char* step, double setup_s,
                             const std::vector<std::pair<std::string, double>>& stages) {
  RETURN_IF_ERROR(LoadTimes());
  step_times_[fmt::format("{:02d}/{}/setup", it, step)] = setup_s;
  for (const auto& [stage, seconds] : stages) {
    step_times_[fmt::format("{:02d}/{}/{}", it, step, stage)] = seconds;
  }
  return OkStatus();
}

Status ScanRun::Step(int it, const char* name, bool resumed) {
  const fs::path path = work_ / "times.json";
  RETURN_IF_ERROR(LoadTimes());
  const std::string key = fmt::format("{:02d}/{}", it, name);
  double seconds = timer_.ElapsedSeconds();
  if (resumed) {
    seconds = step_times_.contains(key) && step_times_.at(key).is_number()
                  ? step_times_.at(key).get<double>()
                  : 0.0;
  } else {
    step_times_[key] = seconds;
    RETURN_IF_ERROR(WriteFileAtomically(path, step_times_.dump(2) + "\n"));
  }
  result_.times.push_back({.iteration = it, .step = name, .seconds = seconds, .resumed = resumed});
  if (!resumed && options_.after_step) RETURN_IF_ERROR(options_.after_step(it, name));
  timer_.Restart();
  return OkStatus();
}

Status ScanRun::Survey() {
  const fs::path path = Dir(0) / "mission.json";
  const bool done = fs::exists(path);
  if (!done) {
    ASSIGN_OR_RETURN(Mission survey,
                     PlanSurvey(options_.roi, options_.camera, hover_, options_.survey));
    survey.takeoff_in_enu = options_.home;
    RETURN_IF_ERROR(WriteMission(survey, path));
  }
  return Step(0, "survey", done);
}

StatusOr<std::unique_ptr<ScanRun::PlanningSpace>> ScanRun::BuildPlanningSpace(int it) const {
  const fs::path previous = Dir(it - 1) / "recon";
  auto space = std::make_unique<PlanningSpace>();
  Timer timer;
  std::string stages;
  auto mark = [&](const char* stage) {
    stages += fmt::format(" {} {:.2f} s", stage, timer.ElapsedSeconds());
    timer.Restart();
  };
  ASSIGN_OR_RETURN(space->preview,
                   ReadMesh(previous / "preview_mesh.ply", MeshReadOptions{.skip_textures = true}));
  mark("preview");
  ASSIGN_OR_RETURN(space->model, ReadColmapModel(previous / "sparse"));
  mark("model");
  // The take-off column is clear (CheckSceneSetup; every flight climbs it):
  // a point that would close it is an outlier (the castle's iteration 1: one
  // of two photos, 1.6 px, 7 m over home, left no flight anywhere).
  const PlanningObstacleOptions obstacle_options{
      .point_margin_m = options_.point_margin_m,
      .clear_column = options_.home,
      .column_radius_m = options_.clearance_m + options_.point_margin_m * std::sqrt(3.0),
      .edge_extension_m = options_.edge_extension_m,
      .rise_m = options_.point_rise_m};
  const TriangleMesh obstacles =
      ScanPlanningObstacles(space->preview, space->model, obstacle_options);
  mark("obstacles");
  ASSIGN_OR_RETURN(space->caster, RayCaster::Build(obstacles));
  mark("bvh");
  space->region = FlightRegion{
      .roi = FlightRegionAround(options_.roi, hover_, FlightMargin(options_)),
      // Planning knows only the preview, not the ground truth.
      .z_min_m = std::min(space->preview.BoundingBox().min().z(), options_.home.z()),
      // No flight needs to climb past the survey's altitude
      // (clear, the survey flew it) by more than the margin;
      // the cells above would only cost time.
      .z_max_m = std::min(kFlightCeilingM,
                          std::max(survey_height_m_, space->preview.BoundingBox().max().z()) +
                              FlightMargin(options_))};
  // Where the drone may go: space the photos saw through (recon/
  // ray_free_space.h: a wall the preview mesh lacks still blocked every line
  // of sight), the survey's altitude and above (the survey's own
  // assumption), and the column over home the survey climbed (its checked
  // clearance: 1 m).
  Eigen::AlignedBox3d bounds;
  for (const Eigen::Vector2d& v : space->region.roi.vertices) {
    bounds.extend(Eigen::Vector3d(v.x(), v.y(), space->region.z_min_m));
    bounds.extend(Eigen::Vector3d(v.x(), v.y(), survey_height_m_));
  }
  ASSIGN_OR_RETURN(RayFreeSpace free_space,
                   RayFreeSpace::Build(space->model, bounds, options_.free_space));
  mark("free space");
  LogInfo("scan: iteration {} planning space ({} obstacle triangles):{}", it,
          obstacles.triangles.size(), stages);
  space->free_space = std::make_unique<RayFreeSpace>(std::move(free_space));
  const Eigen::Vector3d home = options_.home;
  const double survey_height = survey_height_m_;
  space->known_free = [free = space->free_space.get(), home,
                       survey_height](const Eigen::Vector3d& p) {
    if (p.z() >= survey_height) return true;
    if (p.z() >= home.z() && (p - home).head<2>().norm() <= 1.0) return true;
    return free->IsKnownFree(p);
  };
  return space;
}

StatusOr<ordered_json> ScanRun::PredictedCoverage(const TriangleMesh& preview,
                                                  const ColmapModel& model, const ViewPlan& plan,
                                                  const CandidatePositionTest& flyable) const {
  Timer timer;
  const TriangleMesh part = ScanTruthInRoi(preview, options_.roi);
  ordered_json json = {{"of", "the preview mesh in the ROI, by the photos so far and the views"}};
  if (part.triangles.empty()) {
    json["covered_of_coverable"] = nullptr;
    return json;
  }
  ASSIGN_OR_RETURN(const std::unique_ptr<RayCaster> caster, RayCaster::Build(preview));
  ASSIGN_OR_RETURN(std::vector<CoverageView> views, CoverageViewsFromModel(model));
  for (const PlannedView& view : plan.views) {
    views.push_back({.camera = plan.camera,
                     .cam_from_world = CamFromWorldFromYawPitch(view.position, view.yaw_deg,
                                                                view.gimbal_pitch_deg)});
  }
  const CoverageOptions coverage_options = ScanCoverageOptions(options_);
  ASSIGN_OR_RETURN(const CoverageResult coverage,
                   ComputeCoverage(part, *caster, views, coverage_options, flyable));
  json["covered_of_coverable"] = coverage.covered_of_coverable;
  json["covered_area_m2"] = coverage.covered_area_m2;
  json["coverable_area_m2"] = coverage.coverable_area_m2;
  json["seen_of_coverable"] = coverage.seen_of_coverable;
  json["views"] = views.size();
  LogInfo("scan: the views expect {:.1f} % of the preview's coverable surface covered ({:.1f} s)",
          100.0 * coverage.covered_of_coverable, timer.ElapsedSeconds());
  return json;
}

StatusOr<const ScanRun::Planning*> ScanRun::PlanningFor(int it) {
  if (planning_.iteration != it) {
    planning_ = Planning{};
    ASSIGN_OR_RETURN(planning_.space, BuildPlanningSpace(it));
    const ViewMissionOptions mission_options = MissionOptions(*planning_.space);
    ASSIGN_OR_RETURN(planning_.zone,
                     FlightZone::Build(*planning_.space->caster, mission_options.region, hover_,
                                       mission_options.zone, planning_.space->known_free));
    planning_.iteration = it;
  }
  return &planning_;
}

ViewMissionOptions ScanRun::MissionOptions(const PlanningSpace& space) const {
  ViewMissionOptions mission_options;
  mission_options.method = thesis_ ? FlightPlanMethod::kThesis : FlightPlanMethod::kDefault;
  mission_options.zone.clearance_m = options_.clearance_m;
  mission_options.region = space.region;
  mission_options.tour.seed = options_.seed;
  // No time limit: the round limit ends the search, so the tour does not
  // depend on the machine's speed.
  mission_options.tour.time_limit_s = 0.0;
  mission_options.max_flight_time_s = options_.max_flight_time_s;
  return mission_options;
}

Status ScanRun::Views(int it, bool* any_views) {
  const fs::path path = Dir(it) / "views.json";
  const bool done = fs::exists(path);
  if (!done) {
    ASSIGN_OR_RETURN(const Planning* planning, PlanningFor(it));
    const PlanningSpace* space = planning->space.get();
    std::vector<ObservingCamera> observed;
    for (const auto& [id, image] : space->model.images) {
      observed.push_back({.camera = *space->model.FindCamera(image.camera_id),
                          .cam_from_world = image.cam_from_world});
    }
    const PlanViewsOptions view_options{
        .target_gsd_m_per_px = options_.target_gsd_m_per_px,
        .roi = options_.roi,
        // Views may lie where the drone may fly, not only over the ROI: the
        // outer faces of the castle's towers and walls, 5 to 9 m inside its
        // ROI, are seen at the 2 cm distance (11 m) from outside it. On the
        // castle's iteration 3 this took coverage from 93.5 % to 95.7 %.
        .view_region = space->region.roi,
        .home = hover_,
        .wide_angle_deg = options_.EffectiveWideAngleDeg(),
        .hypothesis_weight = thesis_ ? 0.0 : options_.hypothesis_weight,
        .deficiency = {.require_covered = options_.uncovered_targets && !thesis_},
        .cones = {.practical_angle_deg = options_.practical_angle_deg,
                  .clearance_m = options_.clearance_m},
        .selection = {
            .method = thesis_ ? ViewSelectionMethod::kThesis : ViewSelectionMethod::kCoverage,
            .min_gain_footprint_fraction = options_.min_view_gain,
            .seed = options_.seed + static_cast<uint64_t>(it)}};
    // The default method offers the selection only candidates the flight
    // planner will reach: the same flight zone as Plan's (same mesh,
    // region, free space and options), so a target whose best view lies in
    // unknown space gets its best reachable one instead of a view dropped
    // later. The thesis plans views on the mesh alone.
    const FlightZone* zone = thesis_ ? nullptr : &*planning->zone;
    const CandidatePredicate flyable = zone ? CandidatePredicate([zone](const Eigen::Vector3d& p) {
      return zone->ReachableCellFor(p).has_value();
    })
                                            : CandidatePredicate();
    const double setup_s = timer_.ElapsedSeconds();
    ASSIGN_OR_RETURN(PlanViewsResult views,
                     PlanViews(space->preview, observed, options_.camera, view_options, flyable));
    std::string stages = fmt::format("planning space and zone {:.2f} s", setup_s);
    for (const auto& [stage, seconds] : views.seconds) {
      stages += fmt::format(", {} {:.2f} s", stage, seconds);
    }
    LogInfo("scan: iteration {} views: {} of {} candidates; {}", it, views.plan.views.size(),
            views.num_candidates, stages);
    RETURN_IF_ERROR(RecordStages(it, "views", setup_s, views.seconds));
    if (views.plan.views.empty() && views.rejected_not_flyable > 0) {
      // Say why the loop stops: every candidate lies where no flight goes.
      LogWarning(
          "scan: iteration {}: none of {} candidate views is where a flight from home reaches "
          "(the flight zone has {} reachable cells of {} m); the loop stops",
          it, views.rejected_not_flyable, zone ? zone->num_reachable_cells() : 0,
          MissionOptions(*space).zone.resolution_m);
    }
    RETURN_IF_ERROR(WriteViewPlan(views.plan, path));
  }
  RETURN_IF_ERROR(Step(it, "views", done));
  ASSIGN_OR_RETURN(ViewPlan plan, ReadViewPlan(path));
  *any_views = !plan.views.empty();
  // What the plan expects: the coverage of the preview (in the ROI) by the
  // photos so far and the planned views, measured as the truth is (the
  // report puts it beside the measured figure). Its own step: it is an
  // evaluation, not planning.
  const bool predicted = plan.views.empty() || plan.report.contains("predicted");
  if (!predicted) {
    ASSIGN_OR_RETURN(const Planning* planning, PlanningFor(it));
    const FlightZone* zone = thesis_ ? nullptr : &*planning->zone;
    const CandidatePositionTest reach =
        zone ? CandidatePositionTest([zone](const Eigen::Vector3d& p) {
          return zone->ReachableCellFor(p).has_value();
        })
             : CandidatePositionTest();
    ASSIGN_OR_RETURN(
        plan.report["predicted"],
        PredictedCoverage(planning->space->preview, planning->space->model, plan, reach));
    RETURN_IF_ERROR(WriteViewPlan(plan, path));
  }
  return Step(it, "predict", predicted);
}

Status ScanRun::Plan(int it) {
  const fs::path path = Dir(it) / "mission.json";
  const bool done = fs::exists(path);
  if (!done) {
    ASSIGN_OR_RETURN(const ViewPlan plan, ReadViewPlan(Dir(it) / "views.json"));
    ASSIGN_OR_RETURN(const Planning* planning, PlanningFor(it));
    const double setup_s = timer_.ElapsedSeconds();
    ASSIGN_OR_RETURN(ViewMissionResult planned, PlanViewMission(*planning->zone, plan, hover_,
                                                                MissionOptions(*planning->space)));
    std::string stages = fmt::format("planning space {:.2f} s", setup_s);
    for (const auto& [stage, seconds] : planned.seconds) {
      stages += fmt::format(", {} {:.2f} s", stage, seconds);
    }
    LogInfo("scan: iteration {} plan: {} views flown in {} flights; {}", it, planned.num_flown,
            planned.mission.flights.size(), stages);
    RETURN_IF_ERROR(RecordStages(it, "plan", setup_s, planned.seconds));
    planned.mission.takeoff_in_enu = options_.home;
    RETURN_IF_ERROR(WriteMission(planned.mission, path));
  }
  return Step(it, "plan", done);
}

Status ScanRun::Fly(int it) {
  const fs::path mission_path = Dir(it) / "mission.json";
  ASSIGN_OR_RETURN(const Mission mission, ReadMission(mission_path));
  const fs::path flight_dir = Dir(it) / "flight";
  const bool done = FlightDone(flight_dir, mission);
  if (!done) {
    FlyOptions fly_options;
    fly_options.check = FlightCheckOptions{.drone_radius_m = 0.5, .margin_m = 0.5};
    fly_options.name_prefix = fmt::format("i{:02d}_", it);
    fly_options.scene_name = options_.scene.string();
    fly_options.mission_name = mission_path.string();
    ASSIGN_OR_RETURN(const FlyResult flown,
                     FlyMission(mission, renderer_, flight_dir, fly_options));
    RETURN_IF_ERROR(FlightViolationError(flown.check, flight_dir / "flight_report.json"));
  }
  RETURN_IF_ERROR(Step(it, "fly", done));
  ASSIGN_OR_RETURN(const ColmapModel flight_poses, ReadColmapModel(flight_dir / "sparse"));
  RETURN_IF_ERROR(CollectPhotos(flight_dir, flight_poses, work_ / "photos"));
  RETURN_IF_ERROR(AppendPoses(flight_poses, all_poses_));
  result_.photos = static_cast<int>(all_poses_.images.size());
  return OkStatus();
}

Status ScanRun::Evaluate(int it, const fs::path& dir, const ColmapModel& poses) {
  const fs::path path = dir / "eval.json";
  const bool done = fs::exists(path);
  if (!done) {
    const CoverageOptions coverage_options = ScanCoverageOptions(options_);
    ASSIGN_OR_RETURN(const std::vector<CoverageView> views, CoverageViewsFromModel(poses));
    ASSIGN_OR_RETURN(const CandidatePositionTest reachable, Reachable());
    ASSIGN_OR_RETURN(
        const CoverageResult coverage,
        ComputeCoverage(truth_in_roi_, renderer_.ray_caster(), views, coverage_options, reachable));
    ordered_json json = CoverageJson(coverage, coverage_options);
    json["views"] = views.size();
    json["materials"] = MaterialCoverageJson(CoverageByMaterial(coverage, truth_in_roi_));
    RETURN_IF_ERROR(WriteFileAtomically(path, json.dump(2) + "\n"));
  }
  return Step(it, "eval", done);
}

Status ScanRun::Recon(int it, const fs::path& dir, const ColmapModel& poses, const fs::path& photos,
                      const fs::path& database) {
  const fs::path poses_dir = dir / "poses";
  const fs::path recon_dir = dir / "recon";
  const bool done = fs::exists(recon_dir / "report.json");
  if (!done) {
    RETURN_IF_ERROR(WriteColmapModel(poses, poses_dir, ColmapFormat::kText));
    const ReconInput input{.images_dir = photos,
                           .poses_model = poses_dir,
                           .database = database,
                           .out_dir = recon_dir,
                           .truth_mesh = options_.scene};
    ASSIGN_OR_RETURN(const ReconResult recon, Reconstruct(input, options_.recon));
    LogInfo("scan: {}: {} photos, {} points", dir.filename().string(), poses.images.size(),
            recon.model.points3d.size());
  }
  return Step(it, "recon", done);
}

StatusOr<ScanIteration> ScanRun::Report(int it, const fs::path& dir, const ColmapModel& poses,
                                        int new_photos, bool reconstructed) {
  const fs::path path = dir / "report.json";
  if (fs::exists(path)) {
    ASSIGN_OR_RETURN(ordered_json old, ReadJson(path, "iteration report"));
    ASSIGN_OR_RETURN(ScanIteration parsed, ParseIteration(std::move(old), path));
    if (parsed.reconstructed || !reconstructed) return parsed;
  }
  // Not written yet, or written before the model existed.
  ASSIGN_OR_RETURN(const Mission mission, ReadMission(dir / "mission.json"));
  ASSIGN_OR_RETURN(const FlightTimeModel time_model, FlightTimeModel::Create());
  const MissionTime time = EstimateMissionTime(mission, time_model);
  ASSIGN_OR_RETURN(const ordered_json flown,
                   ReadJson(dir / "flight" / "flight_report.json", "flight report"));
  ASSIGN_OR_RETURN(const ordered_json coverage, ReadJson(dir / "eval.json", "coverage"));
  const std::string flown_source = (dir / "flight" / "flight_report.json").string();
  const std::string coverage_source = (dir / "eval.json").string();
  FieldReader flown_reader(flown, "", flown_source);
  const bool has_min = flown_reader.Has("min_clearance_m");
  const ordered_json min_clearance =
      has_min ? ordered_json(flown_reader.Number("min_clearance_m")) : ordered_json(nullptr);
  const double required_clearance = flown_reader.Number("required_clearance_m");
  FieldReader coverage_reader(coverage, "", coverage_source);
  for (const char* key :
       {"covered_of_coverable", "single_view_of_coverable", "seen_of_coverable"}) {
    coverage_reader.Number(key);
  }
  RETURN_IF_ERROR(flown_reader.status());
  RETURN_IF_ERROR(coverage_reader.status());
  // The model against the ground truth: the sparse points' accuracy (to
  // the whole scene) and the preview mesh's completeness (of the part in
  // the ROI), on samples every 0.2 m.
  ordered_json model_json = nullptr;
  if (reconstructed) {
    const ReconMetricsOptions metrics_options{
        .thresholds_m = {0.05, 0.1, 0.2},
        .sampling = {.density_per_m2 = 25.0, .seed = options_.seed}};
    ASSIGN_OR_RETURN(const ColmapModel model, ReadColmapModel(dir / "recon" / "sparse"));
    ASSIGN_OR_RETURN(
        const ReconMetrics points,
        EvaluatePoints(renderer_.scene(), ModelPointPositions(model), metrics_options));
    ASSIGN_OR_RETURN(const TriangleMesh preview, ReadMesh(dir / "recon" / "preview_mesh.ply",
                                                          MeshReadOptions{.skip_textures = true}));
    ASSIGN_OR_RETURN(const ReconMetrics surface,
                     EvaluateMesh(truth_in_roi_, preview, metrics_options));
    model_json = {{"points", points.num_reconstruction_points},
                  {"accuracy_mean_m", points.accuracy_m.mean},
                  {"accuracy_median_m", points.accuracy_m.median},
                  {"accuracy_p90_m", points.accuracy_m.p90},
                  {"accuracy_stddev_m", points.accuracy_m.stddev},
                  {"completeness_5cm", surface.completeness[0]},
                  {"completeness_10cm", surface.completeness[1]},
                  {"completeness_20cm", surface.completeness[2]},
                  {"points_metrics", ReconMetricsJson(points)},
                  {"preview_mesh_metrics", ReconMetricsJson(surface)}};
  }
  // What the views expected (views.json's "predicted"), beside the measured.
  ordered_json predicted = nullptr;
  ordered_json unseen = nullptr;  // the targets no candidate saw
  if (fs::exists(dir / "views.json")) {
    ASSIGN_OR_RETURN(const ordered_json views, ReadJson(dir / "views.json", "views"));
    if (views.is_object() && views.contains("predicted")) predicted = views.at("predicted");
    if (views.is_object() && views.contains("unseen_targets") &&
        views.at("unseen_targets").is_array()) {
      double area = 0.0;
      for (const ordered_json& t : views.at("unseen_targets")) {
        if (t.is_object() && t.contains("area_m2") && t.at("area_m2").is_number()) {
          area += t.at("area_m2").get<double>();
        }
      }
      unseen = {{"targets", views.at("unseen_targets").size()}, {"area_m2", area}};
    }
  }
  // Capture efficiency (DESIGN.md): the photos after the survey against two
  // footprints per covered square metre, flight minutes (survey included)
  // per 100 m^2 covered, and COLMAP's seconds per new photo.
  const double footprint_m2 = static_cast<double>(options_.camera.width) * options_.camera.height *
                              options_.target_gsd_m_per_px * options_.target_gsd_m_per_px;
  const int survey_photos =
      it == 0 ? static_cast<int>(poses.images.size()) : result_.per_iteration.front().total_photos;
  const int planned_photos = static_cast<int>(poses.images.size()) - survey_photos;
  double flight_time_s = time.total_s;
  if (it == -1) {
    flight_time_s += result_.per_iteration.front().time_s;
  } else {
    for (const ScanIteration& before : result_.per_iteration) {
      if (before.iteration < it) flight_time_s += before.time_s;
    }
  }
  const double covered_m2 = coverage_reader.Number("covered_area_m2");
  RETURN_IF_ERROR(coverage_reader.status());
  const std::string recon_key = fmt::format("{:02d}/recon", it);
  const double recon_s = step_times_.is_object() && step_times_.contains(recon_key) &&
                                 step_times_.at(recon_key).is_number()
                             ? step_times_.at(recon_key).get<double>()
                             : 0.0;
  auto number_or_null = [](bool ok, double value) {
    return ok ? ordered_json(value) : ordered_json(nullptr);
  };
  const ordered_json efficiency = {
      {"footprint_m2", footprint_m2},
      {"planned_photos", planned_photos},
      {"e", number_or_null(it != 0 && covered_m2 > 0.0,
                           planned_photos * footprint_m2 / (2.0 * covered_m2))},
      {"e_with_survey",
       number_or_null(covered_m2 > 0.0, poses.images.size() * footprint_m2 / (2.0 * covered_m2))},
      {"flight_min_per_100m2",
       number_or_null(covered_m2 > 0.0, flight_time_s / 60.0 / (covered_m2 / 100.0))},
      {"colmap_s_per_photo",
       number_or_null(reconstructed && recon_s > 0.0 && new_photos > 0, recon_s / new_photos)}};
  const ordered_json json = {
      {"format", "scanplan-scan-iteration"},
      {"version", 1},
      {"iteration", it},
      {"new_photos", new_photos},
      {"total_photos", poses.images.size()},
      {"predicted", predicted},
      {"unseen_targets", unseen},
      {"efficiency", efficiency},
      {"flight",
       {{"flights", mission.flights.size()},
        {"waypoints", mission.NumWaypoints()},
        {"length_m", time.length_m},
        {"time_s", time.total_s},
        {"min_clearance_m", min_clearance},
        {"required_clearance_m", required_clearance}}},
      {"coverage", coverage},
      {"model", model_json},
  };
  RETURN_IF_ERROR(WriteFileAtomically(path, json.dump(2) + "\n"));
  return ParseIteration(json, path);
}

StatusOr<ScanResult> ScanRun::Run() {
  result_.stopped = "max iterations";
  for (int it = 0; it <= options_.max_iterations; ++it) {
    timer_.Restart();
    if (it == 0) {
      RETURN_IF_ERROR(Survey());
    } else {
      bool any_views = false;
      RETURN_IF_ERROR(Views(it, &any_views));
      if (!any_views) {
        result_.stopped = "no views";
        break;
      }
      RETURN_IF_ERROR(Plan(it));
    }
    RETURN_IF_ERROR(Fly(it));
    RETURN_IF_ERROR(Evaluate(it, Dir(it), all_poses_));
    RETURN_IF_ERROR(Recon(it, Dir(it), all_poses_, work_ / "photos", work_ / "database.db"));
    const int previous = it == 0 ? 0 : result_.per_iteration.back().total_photos;
    ASSIGN_OR_RETURN(ScanIteration report,
                     Report(it, Dir(it), all_poses_, result_.photos - previous));
    result_.per_iteration.push_back(std::move(report));
    result_.iterations = it;
    const double coverage = result_.per_iteration.back().covered_of_coverable;
    if (coverage >= options_.target_coverage) {
      result_.stopped = "target coverage met";
      break;
    }
    // The surface this iteration newly covered, as a share of the
    // coverable: the covered share itself can fall, as new photos show
    // surface the candidate positions had missed (eval/coverage.h,
    // coverable_only_by_views); the temple's iteration 2 covered 166 more
    // samples and its share fell from 94.81 to 94.25 %.
    if (it > 0) {
      const ScanIteration& before = result_.per_iteration[it - 1];
      const ScanIteration& now = result_.per_iteration.back();
      const double gain =
          now.coverable_area_m2 > 0.0
              ? (now.covered_area_m2 - before.covered_area_m2) / now.coverable_area_m2
              : 0.0;
      if (gain < options_.min_coverage_gain) {
        result_.stopped = "coverage stopped improving";
        break;
      }
    }
  }
  if (options_.baseline_qgc) {
    // The baselines are comparisons: their failure is reported, not the
    // loop's.
    if (Status status = BaselineQgc(); !status.ok()) {
      if (status.code() == StatusCode::kCancelled) return status;
      LogWarning("scan: the QGroundControl-like baseline failed: {}", status.ToString());
      result_.baseline_error = status.ToString();
    }
    if (Status status = BaselinePro(); !status.ok()) {
      if (status.code() == StatusCode::kCancelled) return status;
      LogWarning("scan: the strong baseline failed: {}", status.ToString());
      result_.baseline_pro_error = status.ToString();
    }
  }
  return result_;
}

Status ScanRun::BaselineQgc() {
  // What a QGroundControl user would fly instead: the same survey, then a
  // Structure Scan (rings around the structure's footprint at the distance
  // of the target GSD, camera level, bottom to top) with the photos the loop
  // took after its survey.
  const fs::path dir = work_ / "baseline_qgc";
  const int survey_photos = result_.per_iteration.front().total_photos;
  const int budget = result_.photos - survey_photos;
  if (budget < 2) return OkStatus();  // the loop stopped after the survey: nothing to compare
  const fs::path mission_path = dir / "mission.json";
  if (fs::exists(mission_path)) {
    // Planned for another photo count (the loop ran further since): the
    // baseline is derived data, measured again from scratch.
    ASSIGN_OR_RETURN(const Mission old, ReadMission(mission_path));
    const ordered_json& o = old.metadata;
    const bool same = o.contains("options") && o.at("options").contains("target_photos") &&
                      o.at("options").at("target_photos") == budget;
    if (!same) {
      LogInfo("scan: baseline_qgc was planned for another photo count; planning it again");
      std::error_code removed;
      fs::remove_all(dir, removed);
      if (removed) {
        return InternalError(fmt::format("{}: cannot remove: {}", dir.string(), removed.message()));
      }
    }
  }
  // The footprint and heights from the survey's model, as a user would draw
  // them on the map; the rings for `photos` photos after the survey.
  ASSIGN_OR_RETURN(const TriangleMesh preview, ReadMesh(Dir(0) / "recon" / "preview_mesh.ply",
                                                        MeshReadOptions{.skip_textures = true}));
  const double ground = options_.home.z();
  ASSIGN_OR_RETURN(const Polygon2d footprint,
                   StructureFootprint(preview, options_.roi, ground, 1.0));
  double top = ground;
  for (const Eigen::Vector3d& p : preview.positions) {
    if (Contains(footprint, p.head<2>()) || Contains(options_.roi, p.head<2>())) {
      top = std::max(top, p.z());
    }
  }
  const double bottom = hover_.z();
  auto plan_rings = [&](int photos) -> StatusOr<Mission> {
    const StructureScanOptions scan{.gsd_m_per_px = options_.target_gsd_m_per_px,
                                    .bottom_height_m = bottom,
                                    .top_height_m = std::clamp(top, bottom, survey_height_m_),
                                    .target_photos = photos,
                                    .transit_height_m = survey_height_m_};
    ASSIGN_OR_RETURN(Mission mission, PlanStructureScan(footprint, options_.camera, hover_, scan));
    mission.takeoff_in_enu = options_.home;
    return mission;
  };
  const bool planned = fs::exists(mission_path);
  if (!planned) {
    ASSIGN_OR_RETURN(const Mission mission, plan_rings(budget));
    RETURN_IF_ERROR(WriteMission(mission, mission_path));
  }
  RETURN_IF_ERROR(Step(-1, "plan", planned));
  ASSIGN_OR_RETURN(const Mission mission, ReadMission(mission_path));
  const fs::path flight_dir = dir / "flight";
  const bool flown = FlightDone(flight_dir, mission);
  if (!flown) {
    FlyOptions fly_options;
    fly_options.check = FlightCheckOptions{.drone_radius_m = 0.5, .margin_m = 0.5};
    // The baseline is measured, not trusted: a ring too near something is
    // reported (min_clearance_m), not refused.
    fly_options.allow_collisions = true;
    fly_options.name_prefix = "qgc_";
    fly_options.scene_name = options_.scene.string();
    fly_options.mission_name = mission_path.string();
    RETURN_IF_ERROR(FlyMission(mission, renderer_, flight_dir, fly_options).status());
  }
  RETURN_IF_ERROR(Step(-1, "fly", flown));
  // Its photos: the survey's and the rings'.
  ASSIGN_OR_RETURN(const ColmapModel survey_poses, ReadColmapModel(Dir(0) / "flight" / "sparse"));
  ASSIGN_OR_RETURN(const ColmapModel ring_poses, ReadColmapModel(flight_dir / "sparse"));
  RETURN_IF_ERROR(CollectPhotos(Dir(0) / "flight", survey_poses, dir / "photos"));
  RETURN_IF_ERROR(CollectPhotos(flight_dir, ring_poses, dir / "photos"));
  ColmapModel poses;
  RETURN_IF_ERROR(AppendPoses(survey_poses, poses));
  RETURN_IF_ERROR(AppendPoses(ring_poses, poses));
  RETURN_IF_ERROR(Evaluate(-1, dir, poses));
  RETURN_IF_ERROR(BaselineQgcSweep(dir, survey_poses, budget, plan_rings));
  if (options_.baseline_recon) {
    RETURN_IF_ERROR(Recon(-1, dir, poses, dir / "photos", dir / "database.db"));
  }
  const bool reconstructed = fs::exists(dir / "recon" / "report.json");
  ASSIGN_OR_RETURN(
      ScanIteration report,
      Report(-1, dir, poses, static_cast<int>(ring_poses.images.size()), reconstructed));
  result_.baseline_qgc = std::move(report);
  return OkStatus();
}

Status ScanRun::BaselinePro() {
  const fs::path dir = work_ / "baseline_pro";
  const fs::path path = dir / "sweep.json";
  const ScanIteration& loop = result_.per_iteration.back();
  if (result_.per_iteration.size() < 2) return OkStatus();  // nothing planned to compare
  double loop_time_s = 0.0;
  for (const ScanIteration& it : result_.per_iteration) loop_time_s += it.time_s;
  // A sweep made for another state of the loop (it ran further since) is
  // measured again.
  bool fresh = fs::exists(path);
  if (fresh) {
    ASSIGN_OR_RETURN(const ordered_json old, ReadJson(path, "strong baseline sweep"));
    fresh = old.is_object() && old.contains("loop_photos") &&
            old.at("loop_photos") == loop.total_photos;
  }
  if (!fresh) {
    // What a professional draws on the map from the survey: the structure's
    // footprint and its top.
    ASSIGN_OR_RETURN(const TriangleMesh preview, ReadMesh(Dir(0) / "recon" / "preview_mesh.ply",
                                                          MeshReadOptions{.skip_textures = true}));
    const double ground = options_.home.z();
    ASSIGN_OR_RETURN(const Polygon2d footprint,
                     StructureFootprint(preview, options_.roi, ground, 1.0));
    double top = ground;
    for (const Eigen::Vector3d& p : preview.positions) {
      if (Contains(footprint, p.head<2>()) || Contains(options_.roi, p.head<2>())) {
        top = std::max(top, p.z());
      }
    }
    const double distance = options_.camera.DistanceForGsd(options_.target_gsd_m_per_px);
    // The grid follows the surface at the GSD's distance (DJI's terrain
    // follow over a DSM, here the survey's preview): each waypoint at
    // least that far over the highest surface within a footprint's quarter
    // of it, never below the survey's altitude floor. Legs between two
    // waypoints are checked against the truth like every flight.
    ASSIGN_OR_RETURN(const std::unique_ptr<RayCaster> dsm, RayCaster::Build(preview));
    const double reach = 0.25 * std::min(options_.camera.width, options_.camera.height) *
                         options_.target_gsd_m_per_px;
    const double sky = preview.BoundingBox().max().z() + 100.0;
    auto surface_height = [&](const Eigen::Vector2d& xy) {
      double height = ground;
      for (const Eigen::Vector2d& offset :
           {Eigen::Vector2d(0, 0), Eigen::Vector2d(reach, 0), Eigen::Vector2d(-reach, 0),
            Eigen::Vector2d(0, reach), Eigen::Vector2d(0, -reach)}) {
        const Eigen::Vector2d at = xy + offset;
        const RayHit hit =
            dsm->Intersect(Eigen::Vector3d(at.x(), at.y(), sky), -Eigen::Vector3d::UnitZ());
        if (hit.hit) height = std::max(height, sky - hit.distance);
      }
      return height;
    };
    const double altitude = std::max(distance, options_.survey.min_altitude_m);
    ASSIGN_OR_RETURN(
        const Mission base_rings,
        PlanStructureScan(
            footprint, options_.camera, hover_,
            StructureScanOptions{.gsd_m_per_px = options_.target_gsd_m_per_px,
                                 .bottom_height_m = hover_.z(),
                                 .top_height_m = std::clamp(top, hover_.z(), top + distance),
                                 .transit_height_m = top + distance}));
    const int base_ring_photos = static_cast<int>(base_rings.NumCaptures());
    const CoverageOptions coverage_options = ScanCoverageOptions(options_);
    ASSIGN_OR_RETURN(const FlightTimeModel time_model, FlightTimeModel::Create());
    ordered_json points = ordered_json::array();
    for (const double density : {1.0, 1.25, 1.5, 2.0, 2.5, 3.0, 4.0}) {
      SurveyOptions grid = options_.survey;
      grid.altitude_m = altitude;
      grid.gsd_m_per_px.reset();
      grid.ground_height_m = ground;
      grid.front_overlap = 1.0 - (1.0 - 0.7) / density;
      grid.side_overlap = 1.0 - (1.0 - 0.6) / density;
      grid.oblique = true;
      grid.orbit = false;
      ASSIGN_OR_RETURN(Mission mission, PlanSurvey(options_.roi, options_.camera, hover_, grid));
      const double transit = std::clamp(top + distance, hover_.z(), kFlightCeilingM);
      for (Flight& flight : mission.flights) {
        for (Waypoint& w : flight.waypoints) {
          if (w.kind == "transit") {
            // Over home: climb to clear everything before the first line.
            w.position_in_enu.z() = std::max(w.position_in_enu.z(), transit);
          } else {
            w.position_in_enu.z() = std::max(
                w.position_in_enu.z(), surface_height(w.position_in_enu.head<2>()) + distance);
          }
        }
      }
      ASSIGN_OR_RETURN(
          const Mission rings,
          PlanStructureScan(footprint, options_.camera, hover_,
                            StructureScanOptions{
                                .gsd_m_per_px = options_.target_gsd_m_per_px,
                                .bottom_height_m = hover_.z(),
                                .top_height_m = std::clamp(top, hover_.z(), top + distance),
                                .target_photos = std::max(
                                    1, static_cast<int>(std::lround(density * base_ring_photos))),
                                .transit_height_m = top + distance}));
      for (const Flight& flight : rings.flights) mission.flights.push_back(flight);
      mission.takeoff_in_enu = options_.home;
      ASSIGN_OR_RETURN(const std::vector<CoverageView> views,
                       CoverageViewsFromMission(mission, options_.camera));
      ASSIGN_OR_RETURN(const CandidatePositionTest reachable, Reachable());
      ASSIGN_OR_RETURN(const CoverageResult coverage,
                       ComputeCoverage(truth_in_roi_, renderer_.ray_caster(), views,
                                       coverage_options, reachable));
      ASSIGN_OR_RETURN(const FlightCheckResult check,
                       CheckFlight(mission, renderer_.ray_caster(),
                                   FlightCheckOptions{.drone_radius_m = 0.5, .margin_m = 0.5}));
      const MissionTime time = EstimateMissionTime(mission, time_model);
      points.push_back({{"density", density},
                        {"front_overlap", grid.front_overlap},
                        {"side_overlap", grid.side_overlap},
                        {"photos", views.size()},
                        {"flights", mission.flights.size()},
                        {"time_s", time.total_s},
                        {"covered_of_coverable", coverage.covered_of_coverable},
                        {"min_clearance_m", check.min_clearance_m}});
      LogInfo("scan: strong baseline at density {:g}: {} photos, {:.1f} min, {:.1f} % covered",
              density, views.size(), time.total_s / 60.0, 100.0 * coverage.covered_of_coverable);
      if (coverage.covered_of_coverable >= loop.covered_of_coverable ||
          static_cast<int>(views.size()) > 4 * loop.total_photos) {
        break;
      }
    }
    const ordered_json json = {
        {"what",
         "a nadir grid and four 45 degree oblique passes following the surface at the target "
         "GSD's distance (terrain follow over the survey's model), and structure-scan rings at "
         "that distance from its footprint, the "
         "same camera; the overlaps' gaps divided by the density and the rings' photos times it, "
         "until it covers as much as the loop or takes 4 times its photos; coverage of its "
         "planned poses (not flown, not reconstructed)"},
        {"grid_altitude_m", altitude},
        {"loop_photos", loop.total_photos},
        {"loop_time_s", loop_time_s},
        {"loop_covered_of_coverable", loop.covered_of_coverable},
        {"points", points}};
    RETURN_IF_ERROR(WriteFileAtomically(path, json.dump(2) + "\n"));
  }
  ASSIGN_OR_RETURN(const ordered_json json, ReadJson(path, "strong baseline sweep"));
  if (!json.is_object() || !json.contains("points") || !json.at("points").is_array()) {
    return DataLossError(
        fmt::format("{}: must be an object with a \"points\" array; delete it to measure again",
                    path.string()));
  }
  result_.baseline_pro_sweep.clear();
  const ordered_json& points = json.at("points");
  for (size_t i = 0; i < points.size(); ++i) {
    FieldReader reader(points[i], fmt::format("points[{}]", i), path.string());
    ScanResult::ProPoint point{.density = reader.Number("density"),
                               .photos = reader.Int("photos", -1),
                               .flights = reader.Int("flights", -1),
                               .time_s = reader.Number("time_s"),
                               .covered_of_coverable = reader.Number("covered_of_coverable"),
                               .min_clearance_m = reader.Number("min_clearance_m")};
    RETURN_IF_ERROR(reader.status());
    result_.baseline_pro_sweep.push_back(point);
  }
  return OkStatus();
}

Status ScanRun::BaselineQgcSweep(const fs::path& dir, const ColmapModel& survey_poses, int budget,
                                 const std::function<StatusOr<Mission>(int photos)>& plan_rings) {
  const fs::path path = dir / "sweep.json";
  if (!fs::exists(path)) {
    const CoverageOptions coverage_options = ScanCoverageOptions(options_);
    ASSIGN_OR_RETURN(const std::vector<CoverageView> survey_views,
                     CoverageViewsFromModel(survey_poses));
    ordered_json points = ordered_json::array();
    for (const int factor : {1, 2, 3, 4}) {
      ASSIGN_OR_RETURN(const Mission rings, plan_rings(factor * budget));
      std::vector<CoverageView> views = survey_views;
      ASSIGN_OR_RETURN(const std::vector<CoverageView> ring_views,
                       CoverageViewsFromMission(rings, options_.camera));
      views.insert(views.end(), ring_views.begin(), ring_views.end());
      ASSIGN_OR_RETURN(const CandidatePositionTest reachable, Reachable());
      ASSIGN_OR_RETURN(const CoverageResult coverage,
                       ComputeCoverage(truth_in_roi_, renderer_.ray_caster(), views,
                                       coverage_options, reachable));
      ASSIGN_OR_RETURN(const FlightCheckResult check,
                       CheckFlight(rings, renderer_.ray_caster(),
                                   FlightCheckOptions{.drone_radius_m = 0.5, .margin_m = 0.5}));
      points.push_back({{"ring_budget", factor * budget},
                        {"photos", views.size()},
                        {"covered_of_coverable", coverage.covered_of_coverable},
                        {"min_clearance_m", check.min_clearance_m}});
    }
    ordered_json json = {{"what",
                          "the QGroundControl-like capture planned for 1-4 times the rings' "
                          "photos, coverage of its planned poses (not flown, not reconstructed)"},
                         {"points", points}};
    RETURN_IF_ERROR(WriteFileAtomically(path, json.dump(2) + "\n"));
  }
  ASSIGN_OR_RETURN(const ordered_json json, ReadJson(path, "baseline sweep"));
  if (!json.is_object() || !json.contains("points") || !json.at("points").is_array()) {
    return DataLossError(
        fmt::format("{}: must be an object with a \"points\" array; delete it to measure the "
                    "sweep again",
                    path.string()));
  }
  result_.baseline_qgc_sweep.clear();
  const ordered_json& points = json.at("points");
  for (size_t i = 0; i < points.size(); ++i) {
    FieldReader reader(points[i], fmt::format("points[{}]", i), path.string());
    ScanResult::BaselinePoint point{.photos = reader.Int("photos", -1),
                                    .covered_of_coverable = reader.Number("covered_of_coverable"),
                                    .min_clearance_m = reader.Number("min_clearance_m")};
    RETURN_IF_ERROR(reader.status());
    result_.baseline_qgc_sweep.push_back(point);
  }
  return OkStatus();
}

ordered_json ResultJson(const ScanResult& result) {
  ordered_json times = ordered_json::array();
  for (const ScanStepTime& t : result.times) {
    times.push_back({{"iteration", t.iteration},
                     {"step", t.step},
                     {"seconds", t.seconds},
                     {"resumed", t.resumed}});
  }
  ordered_json iterations = ordered_json::array();
  for (const ScanIteration& it : result.per_iteration) iterations.push_back(it.json);
  return ordered_json{
      {"format", "scanplan-scan-report"},
      {"version", 2},
      {"iterations", result.iterations},
      {"photos", result.photos},
      {"stopped", result.stopped},
      {"per_iteration", iterations},
      {"baseline_qgc", result.baseline_qgc ? result.baseline_qgc->json : ordered_json(nullptr)},
      {"times", times}};
}

}  // namespace

StatusOr<ScanResult> RunScan(const ScanOptions& options, const fs::path& work) {
  RETURN_IF_ERROR(options.Check());
  ASSIGN_OR_RETURN(TriangleMesh scene_mesh, ReadMesh(options.scene));
  ASSIGN_OR_RETURN(const std::unique_ptr<Renderer> renderer,
                   Renderer::Create(std::move(scene_mesh), RenderOptions{}));
  const double survey_height =
      options.survey.ground_height_m +
      (options.survey.altitude_m ? *options.survey.altitude_m
                                 : options.camera.DistanceForGsd(*options.survey.gsd_m_per_px));
  RETURN_IF_ERROR(
      CheckSceneSetup(options, renderer->scene(), renderer->ray_caster(), survey_height));
  std::error_code error;
  fs::create_directories(work, error);
  if (error)
    return InternalError(fmt::format("{}: cannot create: {}", work.string(), error.message()));
  RETURN_IF_ERROR(CheckOrWriteFingerprint(options, work));
  ScanRun run(options, work, *renderer, survey_height);
  ASSIGN_OR_RETURN(ScanResult result, run.Run());
  // The loop's own figures first: nothing after this can lose them.
  RETURN_IF_ERROR(WriteFileAtomically(work / "report.json", ResultJson(result).dump(2) + "\n"));
  if (options.compare_thesis && options.method != "thesis") {
    // The thesis's loop from the same survey: its own folder and COLMAP
    // database (photo names repeat across the two), iteration 0 copied.
    const fs::path sub = work / "thesis";
    if (!fs::exists(sub / "iter_00" / "report.json")) {
      fs::remove_all(sub / "iter_00", error);
      fs::create_directories(sub / "photos", error);
      if (!error)
        fs::copy(ScanIterationDir(work, 0), sub / "iter_00", fs::copy_options::recursive, error);
      if (!error) {
        fs::copy(ScanIterationDir(work, 0) / "flight" / "images", sub / "photos",
                 fs::copy_options::overwrite_existing, error);
      }
      if (error) {
        return InternalError(
            fmt::format("{}: cannot copy the survey in: {}", sub.string(), error.message()));
      }
    }
    ScanOptions thesis = options;
    thesis.method = "thesis";
    thesis.compare_thesis = false;
    thesis.uncovered_targets = false;  // the thesis targets large triangles only
    thesis.baseline_qgc = false;
    thesis.write_report = false;
    const StatusOr<ScanResult> compared = RunScan(thesis, sub);
    if (compared.ok()) {
      result.thesis = ScanResult::Comparison{.iterations = compared->iterations,
                                             .stopped = compared->stopped,
                                             .per_iteration = compared->per_iteration};
    } else if (compared.status().code() == StatusCode::kCancelled) {
      return compared.status();
    } else {
      // A comparison: its failure is reported, not the loop's.
      LogWarning("scan: the thesis method's loop failed: {}", compared.status().ToString());
      result.thesis_error = compared.status().ToString();
    }
  }
  RETURN_IF_ERROR(WriteFileAtomically(work / "report.json", ResultJson(result).dump(2) + "\n"));
  if (options.write_report) RETURN_IF_ERROR(WriteScanReport(options, result, work, *renderer));
  return result;
}

}  // namespace scanplan
