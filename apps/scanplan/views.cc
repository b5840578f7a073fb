// scanplan views --mesh MESH [--model COLMAP_MODEL] --gsd G --out views.json:
// view planning (thesis 2.3): the surface with too little detail
// (analysis/deficiency.h), clustered (clustering/dbscan.h), camera cones
// with a clear line of sight (viewpoints/camera_cones.h) and the views
// chosen from them (viewpoints/view_selection.h). Writes views.json, and
// views.ply (targets coloured by cluster, chosen cameras white) to look at.

#include <fmt/format.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <variant>
#include <vector>

#include "cli_parse.h"
#include "command.h"
#include "scanplan/analysis/deficiency.h"
#include "scanplan/analysis/targets.h"
#include "scanplan/clustering/dbscan.h"
#include "scanplan/geometry/raycaster.h"
#include "scanplan/io/colmap_model.h"
#include "scanplan/io/file_util.h"
#include "scanplan/io/mesh_io.h"
#include "scanplan/util/timer.h"
#include "scanplan/viewpoints/camera_cones.h"
#include "scanplan/viewpoints/view_plan.h"
#include "scanplan/viewpoints/view_selection.h"

namespace scanplan::cli {
namespace {

namespace fs = std::filesystem;
using nlohmann::ordered_json;

struct ViewsArgs {
  std::string mesh;
  std::string model;
  std::string roi;
  std::string home;
  std::string camera;
  double gsd_m_per_px = 0.01;
  double clearance_m = CameraConeOptions{}.clearance_m;
  std::string method = "coverage";
  std::string target = "deficient";
  double max_edge_m = DeficiencyOptions{}.max_edge_length_m;
  double practical_angle_deg = CameraConeOptions{}.practical_angle_deg;
  int sphere_points = CameraConeOptions{}.num_sphere_points;
  int max_samples = ViewSelectionOptions{}.max_samples_per_target;
  double epsilon_m = DbscanOptions{}.epsilon_m;
  int min_points = DbscanOptions{}.min_points;
  int max_points = DbscanOptions{}.max_points;
  double max_angle_deg = DbscanOptions{}.max_angle_deg;
  uint64_t seed = 1;
  std::string out;
};

ordered_json Vec3(const Eigen::Vector3d& v) { return ordered_json::array({v.x(), v.y(), v.z()}); }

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
TriangleMesh SplatMesh(const std::vector<SurfaceTarget>& targets) {
  TriangleMesh mesh;
  for (const SurfaceTarget& t : targets) {
    const Eigen::Vector3d n = t.normal.normalized();
    const Eigen::Vector3d u = n.unitOrthogonal();
    const Eigen::Vector3d v = n.cross(u);
    // Equilateral triangle of circumradius r has area 3 * sqrt(3) / 4 * r^2.
    const double r = std::sqrt(std::max(2.0 * t.area_m2, 1e-8) * 4.0 / (3.0 * std::sqrt(3.0)));
    const int base = static_cast<int>(mesh.positions.size());
    for (int k = 0; k < 3; ++k) {
      const double angle = 2.0 * M_PI * k / 3.0;
      mesh.positions.push_back(t.position + r * (std::cos(angle) * u + std::sin(angle) * v));
    }
    mesh.triangles.emplace_back(base, base + 1, base + 2);
  }
  return mesh;
}

struct StageTimes {
  std::vector<std::pair<std::string, double>> seconds;
  Timer timer;
  void Mark(std::string stage) {
    seconds.emplace_back(std::move(stage), timer.ElapsedSeconds());
    timer = Timer();
  }
  double Total() const {
    double total = 0;
    for (const auto& [stage, s] : seconds) total += s;
    return total;
  }
};

Status Run(const ViewsArgs& args) {
  const bool target_all = args.target == "all";
  StageTimes times;

  // ---- Inputs.
  std::optional<ColmapModel> model;
  if (!args.model.empty()) {
    ASSIGN_OR_RETURN(ColmapModel read, ReadColmapModel(args.model));
    model = std::move(read);
  }
  std::optional<Camera> camera;
  if (!args.camera.empty()) {
    ASSIGN_OR_RETURN(Camera parsed, ParseCamera(args.camera, "--camera"));
    camera = parsed;
  } else if (model && !model->cameras.empty()) {
    camera = model->cameras.at(0).second;
  } else {
    return InvalidArgumentError("--camera is needed (MODEL,W,H,params or a preset: " +
                                CameraPresetNames() + ") unless --model gives the camera");
  }
  Polygon2d roi;
  if (!args.roi.empty()) {
    ASSIGN_OR_RETURN(roi, ParseRoi(args.roi, "--roi"));
  }
  std::optional<Eigen::Vector3d> home;
  if (!args.home.empty()) {
    ASSIGN_OR_RETURN(Eigen::Vector3d parsed, ParseVector3(args.home, "--home"));
    home = parsed;
  }
  if (!(args.gsd_m_per_px > 0)) {
    return InvalidArgumentError(
        fmt::format("--gsd = {} must be > 0 (metres per pixel)", args.gsd_m_per_px));
  }
  // The camera's footprint at the target GSD: flagged triangles are split to
  // a quarter of its shorter side, so each cluster point is well inside one photo.
  const double footprint_m = std::min(camera->width, camera->height) * args.gsd_m_per_px;
  const DeficiencyOptions deficiency_options{.max_edge_length_m = args.max_edge_m,
                                             .target_all = target_all,
                                             .max_subdivided_edge_m = footprint_m / 4.0,
                                             .target_gsd_m_per_px = args.gsd_m_per_px};
  RETURN_IF_ERROR(deficiency_options.Check());
  const DbscanOptions dbscan_options{.epsilon_m = args.epsilon_m,
                                     .min_points = args.min_points,
                                     .max_points = args.max_points,
                                     .max_angle_deg = args.max_angle_deg};
  RETURN_IF_ERROR(dbscan_options.Check());
  const CameraConeOptions cone_options{.practical_angle_deg = args.practical_angle_deg,
                                       .num_sphere_points = args.sphere_points,
                                       .target_gsd_m_per_px = args.gsd_m_per_px,
                                       .clearance_m = args.clearance_m};
  RETURN_IF_ERROR(cone_options.Check());
  const ViewSelectionOptions selection_options{.method = args.method == "thesis"
                                                             ? ViewSelectionMethod::kThesis
                                                             : ViewSelectionMethod::kCoverage,
                                               .target_gsd_m_per_px = args.gsd_m_per_px,
                                               .seed = args.seed,
                                               .max_samples_per_target = args.max_samples};
  RETURN_IF_ERROR(selection_options.Check());

  // Planning never looks at colour: the textures are not decoded.
  ASSIGN_OR_RETURN(auto surface,
                   ReadMeshOrPointCloud(args.mesh, MeshReadOptions{.skip_textures = true}));
  times.Mark("read");

  // ---- 1. Targets: the deficient surface (or all of it).
  std::vector<SurfaceTarget> targets;
  std::array<DeficiencyResult::ClassTotal, 3> totals{};
  std::unique_ptr<RayCaster> caster;
  if (auto* cloud = std::get_if<PointCloud>(&surface)) {
    if (!target_all) {
      return InvalidArgumentError(fmt::format(
          "{}: is a point cloud ({} points, no triangles); the triangle-size test needs a mesh: "
          "pass --target all to plan full coverage of the points",
          args.mesh, cloud->size()));
    }
    // Normals from the 10 nearest neighbours, facing up out of the scene
    // (or towards home); each point becomes a small disc-like triangle for
    // the line-of-sight and clearance tests.
    const Eigen::AlignedBox3d box = cloud->BoundingBox();
    const Eigen::Vector3d hint =
        home.value_or(box.center() + Eigen::Vector3d(0, 0, 2.0 * box.sizes().norm()));
    ASSIGN_OR_RETURN(targets, TargetsFromPointCloud(*cloud, 10, hint));
    ASSIGN_OR_RETURN(caster, RayCaster::Build(SplatMesh(targets)));
    auto& deficient = totals[static_cast<int>(SurfaceClass::kDeficient)];
    deficient.triangles = static_cast<int>(targets.size());
    for (const SurfaceTarget& t : targets) deficient.area_m2 += t.area_m2;
  } else {
    const TriangleMesh& mesh = std::get<TriangleMesh>(surface);
    std::vector<ObservingCamera> cameras;
    if (model) {
      for (const auto& [id, image] : model->images) {
        cameras.push_back({.camera = *model->FindCamera(image.camera_id),
                           .cam_from_world = image.cam_from_world});
      }
    }
    ASSIGN_OR_RETURN(caster, RayCaster::Build(mesh));
    ASSIGN_OR_RETURN(const DeficiencyResult deficiency,
                     FindDeficientSurface(mesh, cameras, deficiency_options, caster.get()));
    targets = TargetsFromDeficiency(deficiency);
    totals = deficiency.totals;
  }
  // Only the surface inside the ROI is planned for: the preview mesh of a
  // survey reaches well beyond it, and a target outside it could only be
  // seen from outside.
  int outside_roi_targets = 0;
  double outside_roi_area_m2 = 0.0;
  if (!roi.vertices.empty()) {
    std::erase_if(targets, [&](const SurfaceTarget& t) {
      if (Contains(roi, t.position.head<2>())) return false;
      ++outside_roi_targets;
      outside_roi_area_m2 += t.area_m2;
      return true;
    });
  }
  const size_t num_planned_targets = targets.size();
  times.Mark("deficiency");

  // ---- 2. Clusters.
  std::vector<ClusterPoint> points;
  points.reserve(targets.size());
  for (const SurfaceTarget& t : targets) {
    points.push_back(
        {.position = t.position, .normal = t.normal, .weight = std::max(t.area_m2, 1e-12)});
  }
  ASSIGN_OR_RETURN(const DbscanResult clusters, Dbscan(points, dbscan_options));
  times.Mark("clustering");

  // ---- 3. Camera cones. The look-at point is the cluster centroid snapped
  // onto the surface (a curved cluster's centroid lies inside it, where no
  // line of sight reaches).
  std::vector<ViewTarget> view_targets;
  for (const Cluster& cluster : clusters.clusters) {
    ViewTarget target{.look_at = caster->ClosestPoint(cluster.centroid).point,
                      .normal = cluster.mean_normal};
    for (const int member : cluster.members) {
      target.sample_positions.push_back(targets[member].position);
      target.sample_normals.push_back(targets[member].normal);
      target.sample_areas.push_back(targets[member].area_m2);
    }
    view_targets.push_back(std::move(target));
  }
  CameraConeStats cone_stats;
  ASSIGN_OR_RETURN(const std::vector<CandidateView> candidates,
                   CameraCones(view_targets, *camera, *caster, roi, cone_options, &cone_stats));
  times.Mark("camera_cones");

  // ---- 4. Views.
  ASSIGN_OR_RETURN(const ViewSelectionResult selection,
                   SelectViews(candidates, view_targets, *camera, *caster, selection_options));
  times.Mark("selection");

  // ---- Output.
  ordered_json classes = ordered_json::object();
  for (int c = 0; c < 3; ++c) {
    classes[std::string(SurfaceClassName(static_cast<SurfaceClass>(c)))] = {
        {"triangles", totals[c].triangles}, {"area_m2", totals[c].area_m2}};
  }
  ordered_json cluster_json = ordered_json::array();
  for (size_t i = 0; i < clusters.clusters.size(); ++i) {
    const Cluster& c = clusters.clusters[i];
    cluster_json.push_back(
        {{"id", i},
         {"centroid", Vec3(c.centroid)},
         {"look_at", Vec3(view_targets[i].look_at)},
         {"normal", Vec3(c.mean_normal)},
         {"area_m2", c.weight},
         {"points", c.members.size()},
         {"candidates",
          cone_stats.candidates_per_target.empty() ? 0 : cone_stats.candidates_per_target[i]},
         {"views", selection.views_per_target.empty() ? 0 : selection.views_per_target[i]}});
  }
  ViewPlan plan{.camera = *camera,
                .gsd_m_per_px = args.gsd_m_per_px,
                .clearance_m = args.clearance_m,
                .home = home};
  PointCloud ply;
  for (size_t i = 0; i < selection.chosen.size(); ++i) {
    const CandidateView& v = candidates[selection.chosen[i]];
    plan.views.push_back({.id = static_cast<int>(i),
                          .position = v.position,
                          .look_at = v.look_at,
                          .yaw_deg = v.yaw_deg,
                          .gimbal_pitch_deg = v.gimbal_pitch_deg,
                          .cluster = v.target});
  }
  for (size_t i = 0; i < targets.size(); ++i) {
    ply.positions.push_back(targets[i].position);
    ply.colors.push_back(ClusterColor(clusters.labels[i]));
  }
  for (const int chosen : selection.chosen) {
    ply.positions.push_back(candidates[chosen].position);
    ply.colors.push_back(Eigen::Vector3f::Ones());
  }
  ordered_json stage_seconds = ordered_json::object();
  for (const auto& [stage, s] : times.seconds) stage_seconds[stage] = s;
  plan.report = {
      {"mesh", args.mesh},
      {"target", args.target},
      {"method", args.method},
      {"distance_m", camera->DistanceForGsd(args.gsd_m_per_px)},
      {"surface", classes},
      {"outside_roi", {{"targets", outside_roi_targets}, {"area_m2", outside_roi_area_m2}}},
      {"clusters", cluster_json},
      {"noise_points", clusters.num_noise},
      {"candidates", candidates.size()},
      {"rejected",
       {{"line_of_sight", cone_stats.rejected_line_of_sight},
        {"clearance", cone_stats.rejected_clearance},
        {"roi", cone_stats.rejected_roi},
        {"pitch", cone_stats.rejected_pitch}}},
      {"covered_area_m2", selection.covered_area_m2},
      {"target_area_m2", selection.total_area_m2},
      {"seconds", stage_seconds},
  };
  const fs::path out = args.out;
  RETURN_IF_ERROR(WriteViewPlan(plan, out));
  fs::path ply_path = out;
  ply_path.replace_extension(".ply");
  if (!ply.positions.empty()) RETURN_IF_ERROR(WritePly(ply, ply_path));

  const auto& deficient = totals[static_cast<int>(SurfaceClass::kDeficient)];
  const auto& textureless = totals[static_cast<int>(SurfaceClass::kTextureless)];
  if (num_planned_targets == 0) {
    std::printf(
        "views: no surface needs new photos (%d triangles, %.1f m^2 textureless; %.1f m^2 "
        "deficient outside the ROI); no views -> %s\n",
        textureless.triangles, textureless.area_m2, outside_roi_area_m2, out.c_str());
    return OkStatus();
  }
  std::string stages;
  for (const auto& [stage, s] : times.seconds) stages += fmt::format(" {} {:.2f}s", stage, s);
  std::printf(
      "%s\n",
      fmt::format(
          "views: {} deficient triangles ({:.1f} m^2; {:.1f} m^2 outside the ROI), {} textureless "
          "({:.1f} m^2), {} clusters ({} noise points), {} candidates, {} views chosen ({:.0f} % "
          "of {:.1f} m^2 seen twice) -> {} |{} | total {:.2f}s",
          deficient.triangles, deficient.area_m2, outside_roi_area_m2, textureless.triangles,
          textureless.area_m2, clusters.clusters.size(), clusters.num_noise, candidates.size(),
          selection.chosen.size(),
          selection.total_area_m2 > 0 ? 100.0 * selection.covered_area_m2 / selection.total_area_m2
                                      : 0.0,
          selection.total_area_m2, out.string(), stages, times.Total())
          .c_str());
  return OkStatus();
}

}  // namespace

Command RegisterViews(CLI::App& app) {
  CLI::App* sub = app.add_subcommand(
      "views",
      "Plan the next photos: find the surface with too little detail, cluster it, and choose "
      "views with a clear line of sight at the target GSD (thesis 2.3)");
  auto args = std::make_shared<ViewsArgs>();
  sub->add_option("--mesh", args->mesh, "Preview mesh (or model) in ENU metres")->required();
  sub->add_option("--model", args->model,
                  "COLMAP model of the photos taken so far (textureless test; its camera is the "
                  "default --camera)");
  sub->add_option("--roi", args->roi, "Region of interest: x1,y1;x2,y2;... | rect:... | @file");
  sub->add_option("--home", args->home, "Take-off point x,y,z (kept for flight planning)");
  sub->add_option("--camera", args->camera, "Camera MODEL,W,H,params or a preset");
  sub->add_option("--gsd", args->gsd_m_per_px, "Target ground sample distance, metres per pixel")
      ->required();
  sub->add_option("--clearance", args->clearance_m, "Minimum distance of a view from the mesh, m")
      ->capture_default_str();
  sub->add_option("--method", args->method, "thesis (two random views per cluster) or coverage")
      ->check(CLI::IsMember({"thesis", "coverage"}))
      ->capture_default_str();
  sub->add_option("--target", args->target,
                  "deficient (large triangles only) or all (full coverage of the model)")
      ->check(CLI::IsMember({"deficient", "all"}))
      ->capture_default_str();
  sub->add_option("--max-edge", args->max_edge_m,
                  "A triangle with an edge longer than this has too little detail, m")
      ->capture_default_str();
  sub->add_option("--practical-angle", args->practical_angle_deg,
                  "Views within this angle of a cluster's normal, degrees")
      ->capture_default_str();
  sub->add_option("--epsilon", args->epsilon_m, "DBSCAN radius, m")->capture_default_str();
  sub->add_option("--min-points", args->min_points, "DBSCAN MinPoints")->capture_default_str();
  sub->add_option("--max-points", args->max_points, "DBSCAN MaxPoints (0 = unlimited)")
      ->capture_default_str();
  sub->add_option("--max-angle", args->max_angle_deg, "DBSCAN MaxAngle, degrees")
      ->capture_default_str();
  sub->add_option("--sphere-points", args->sphere_points,
                  "Fibonacci sphere size the candidate cones are cut from (whole sphere)")
      ->capture_default_str();
  sub->add_option("--max-samples", args->max_samples,
                  "Surface samples per cluster used to score views (0 = all)")
      ->capture_default_str();
  sub->add_option("--seed", args->seed, "Seed of the thesis method's random choice")
      ->capture_default_str();
  sub->add_option("--out", args->out, "views.json to write (and views.ply beside it)")->required();
  return {.name = "views", .app = sub, .run = [args] { return Run(*args); }};
}

}  // namespace scanplan::cli
