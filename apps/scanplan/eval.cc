// scanplan eval coverage|recon: the measures of DESIGN.md "What is
// measured" against a ground-truth mesh.
//   eval coverage --scene GT --cameras COLMAP_MODEL --gsd G: multi-view
//     coverage of the scene by the model's photos (eval/coverage.h);
//   eval recon --scene GT (--model M | --mesh MESH | --points PLY):
//     accuracy and completeness of a reconstruction (eval/recon_metrics.h).
// Each prints one summary line, or JSON with --json.

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <vector>

#include "cli_parse.h"
#include "command.h"
#include "flag_names.h"
#include "scanplan/eval/coverage.h"
#include "scanplan/eval/eval_json.h"
#include "scanplan/eval/recon_metrics.h"
#include "scanplan/flight/flight_zone.h"
#include "scanplan/geometry/mesh_stats.h"
#include "scanplan/geometry/polygon.h"
#include "scanplan/io/colmap_model.h"
#include "scanplan/io/json_fields.h"
#include "scanplan/io/mesh_io.h"
#include "scanplan/util/timer.h"

namespace scanplan::cli {
namespace {

using nlohmann::ordered_json;

// Sampling density from a spacing in metres (one sample per spacing^2).
StatusOr<double> DensityFromSpacing(double spacing_m) {
  if (!(spacing_m > 0.0) || !std::isfinite(spacing_m)) {
    return InvalidArgumentError(fmt::format(
        "--spacing = {} must be > 0 and finite (metres between surface samples)", spacing_m));
  }
  return 1.0 / (spacing_m * spacing_m);
}

StatusOr<TriangleMesh> ReadScene(const std::string& path, std::string_view option) {
  StatusOr<TriangleMesh> mesh = ReadMesh(path, {.skip_textures = true});
  if (!mesh.ok()) return mesh.status().WithContext(option);
  return mesh;
}

// ---- eval coverage

struct CoverageArgs {
  std::string scene;
  std::string cameras;
  double gsd_m_per_px = 0.0;
  double clearance_m = CoverageOptions{}.clearance_m;
  double spacing_m = 0.25;
  double min_height_m = -std::numeric_limits<double>::infinity();
  double max_incidence_deg = CoverageOptions{}.max_incidence_deg;
  double min_triangulation_angle_deg = CoverageOptions{}.min_triangulation_angle_deg;
  double gsd_tolerance = CoverageOptions{}.gsd_tolerance;
  int directions = CoverageOptions{}.num_coverable_directions;
  uint64_t seed = 1;
  std::string labels;
  std::string roi;
  std::string reach_from;
  bool json = false;
};

// Colours of the labels in the --labels cloud.
Eigen::Vector3f LabelColor(CoverageLabel label) {
  switch (label) {
    case CoverageLabel::kUncoverable:
      return {0.45f, 0.45f, 0.45f};  // grey
    case CoverageLabel::kUnseen:
      return {0.9f, 0.1f, 0.1f};  // red
    case CoverageLabel::kSeen:
      return {1.0f, 0.8f, 0.0f};  // yellow
    case CoverageLabel::kCovered:
      return {0.1f, 0.75f, 0.2f};  // green
  }
  return {0.0f, 0.0f, 0.0f};
}

Status RunCoverage(const CoverageArgs& args) {
  if (!(args.gsd_m_per_px > 0.0) || !std::isfinite(args.gsd_m_per_px)) {
    return InvalidArgumentError(
        fmt::format("--gsd = {} must be > 0 (metres per pixel)", args.gsd_m_per_px));
  }
  ASSIGN_OR_RETURN(const double density, DensityFromSpacing(args.spacing_m));
  const CoverageOptions options{.target_gsd_m_per_px = args.gsd_m_per_px,
                                .gsd_tolerance = args.gsd_tolerance,
                                .max_incidence_deg = args.max_incidence_deg,
                                .min_triangulation_angle_deg = args.min_triangulation_angle_deg,
                                .sampling = {.density_per_m2 = density, .seed = args.seed},
                                .clearance_m = args.clearance_m,
                                .min_height_m = args.min_height_m,
                                .num_coverable_directions = args.directions};
  RETURN_IF_ERROR(options.Check());
  const Timer timer;
  ASSIGN_OR_RETURN(const TriangleMesh scene, ReadScene(args.scene, "--scene"));
  StatusOr<ColmapModel> model = ReadColmapModel(args.cameras);
  if (!model.ok()) return model.status().WithContext("--cameras");
  if (model->images.empty()) {
    return InvalidArgumentError(fmt::format(
        "--cameras {}: the model has no images, so no cameras to measure; give the model of the "
        "flown photos (e.g. scanplan fly's sparse/)",
        args.cameras));
  }
  ASSIGN_OR_RETURN(const std::vector<CoverageView> views, CoverageViewsFromModel(*model));
  // The scan loop's figure: the part in the ROI, occluded by the whole
  // scene, coverable from positions a flight from --reach-from reaches.
  Polygon2d roi;
  if (!args.roi.empty()) {
    ASSIGN_OR_RETURN(roi, ParseRoi(args.roi, "--roi"));
  }
  Eigen::Vector3d home = Eigen::Vector3d::Zero();
  if (!args.reach_from.empty()) {
    if (args.roi.empty()) {
      return InvalidArgumentError(
          "--reach-from needs --roi: the flights' region is the ROI grown by the scan's margin");
    }
    ASSIGN_OR_RETURN(home, ParseVector3(args.reach_from, "--reach-from"));
  }
  ASSIGN_OR_RETURN(const std::unique_ptr<RayCaster> caster, RayCaster::Build(scene));
  const TriangleMesh measured = args.roi.empty() ? scene : CropByCentroid(scene, roi);
  std::optional<FlightZone> reach;
  if (!args.reach_from.empty()) {
    // As a scan's: from the hover over home, the clearance and 1 m up.
    StatusOr<FlightZone> zone =
        ScanReachZone(*caster, roi, home + Eigen::Vector3d(0, 0, args.clearance_m + 1.0),
                      std::min(scene.BoundingBox().min().z(), home.z()), args.clearance_m);
    if (!zone.ok()) return zone.status().WithContext("--reach-from");
    reach.emplace(std::move(zone).value());
  }
  const double read_s = timer.ElapsedSeconds();
  const Timer compute_timer;
  ASSIGN_OR_RETURN(const CoverageResult result,
                   ComputeCoverage(measured, *caster, views, options,
                                   reach ? ReachableTest(*reach) : PointPredicate()));
  const double compute_s = compute_timer.ElapsedSeconds();

  if (!args.labels.empty()) {
    PointCloud cloud;
    cloud.positions.reserve(result.samples.size());
    for (size_t i = 0; i < result.samples.size(); ++i) {
      cloud.positions.push_back(result.samples[i].position);
      cloud.normals.push_back(result.samples[i].normal.cast<float>());
      cloud.colors.push_back(LabelColor(result.labels[i]));
    }
    RETURN_IF_ERROR(WritePly(
        cloud, args.labels,
        {.comments = {"scanplan eval coverage: grey uncoverable, red unseen, yellow seen (not "
                      "covered), green covered"}}));
  }

  if (args.json) {
    ordered_json json = {{"scene", args.scene}, {"cameras", args.cameras}, {"views", views.size()}};
    json.update(CoverageJson(result, options));
    json["materials"] = MaterialCoverageJson(CoverageByMaterial(result, measured));
    json["spacing_m"] = args.spacing_m;
    json["seconds"] = {{"read", read_s}, {"coverage", compute_s}};
    std::printf("%s\n", JsonText(json, 2).c_str());
  } else {
    std::printf(
        "%s\n",
        fmt::format("eval coverage: {:.1f} % covered (>= 2 views, >= {:g} deg apart) of "
                    "{:.1f} m^2 coverable ({:.1f} % of all {:.1f} m^2); single-view "
                    "{:.1f} %, seen {:.1f} % of coverable; {} views at GSD {:g} m/px, {} "
                    "samples, {:.2f} s",
                    100.0 * result.covered_of_coverable, options.min_triangulation_angle_deg,
                    result.coverable_area_m2, 100.0 * result.covered_of_total, result.total_area_m2,
                    100.0 * result.single_view_of_coverable, 100.0 * result.seen_of_coverable,
                    views.size(), args.gsd_m_per_px, result.num_samples, compute_s)
            .c_str());
    for (const MaterialCoverage& row : CoverageByMaterial(result, measured)) {
      std::printf("  %s\n", fmt::format("{}: {:.1f} % of {:.1f} m^2 coverable ({} samples)",
                                        row.material, 100.0 * row.covered_of_coverable,
                                        row.coverable_area_m2, row.num_samples)
                                .c_str());
    }
  }
  return OkStatus();
}

FlagNames EvalCoverageFlagNames() {
  // What the library's messages call this command's flags (flag_names.h).
  return {{"clearance_m", "--clearance"},
          {"gsd_tolerance", "--gsd-tolerance"},
          {"max_incidence_deg", "--max-incidence"},
          {"min_height_m", "--min-height"},
          {"min_triangulation_angle_deg", "--min-angle"},
          {"num_coverable_directions", "--directions"},
          {"spacing_m", "--spacing"},
          {"target_gsd_m_per_px", "--gsd"}};
}

Command AddEvalCoverage(CLI::App& eval) {
  CLI::App* sub = eval.add_subcommand(
      "coverage", "Multi-view coverage of a ground-truth mesh by the photos of a COLMAP model");
  auto args = std::make_shared<CoverageArgs>();
  sub->add_option("--scene", args->scene, "Ground-truth mesh (ENU metres)")->required();
  sub->add_option("--cameras", args->cameras, "COLMAP model folder with the photos' poses")
      ->required();
  sub->add_option("--gsd", args->gsd_m_per_px, "Target ground sample distance, metres per pixel")
      ->required();
  sub->add_option("--clearance", args->clearance_m,
                  "Least distance of an allowed viewpoint from the mesh, m (coverable test)")
      ->capture_default_str();
  sub->add_option("--spacing", args->spacing_m, "Spacing of the surface samples, m")
      ->capture_default_str();
  sub->add_option("--min-height", args->min_height_m,
                  "Lowest allowed viewpoint height, m (the scene's lowest point in any case)");
  sub->add_option("--max-incidence", args->max_incidence_deg,
                  "Largest angle between a surface normal and the view, degrees")
      ->capture_default_str();
  sub->add_option("--min-angle", args->min_triangulation_angle_deg,
                  "Least triangulation angle of two views for 'covered', degrees")
      ->capture_default_str();
  sub->add_option("--gsd-tolerance", args->gsd_tolerance,
                  "A sample is seen up to GSD x this factor")
      ->capture_default_str();
  sub->add_option("--directions", args->directions,
                  "Candidate directions per sample for the coverable test")
      ->capture_default_str();
  sub->add_option("--seed", args->seed, "Seed of the surface samples")->capture_default_str();
  sub->add_option("--labels", args->labels,
                  "Write the samples as a PLY point cloud coloured by class (grey uncoverable, "
                  "red unseen, yellow seen, green covered)");
  sub->add_option("--roi", args->roi,
                  "Measure only the triangles whose centroid lies in this ROI (occluded by the "
                  "whole scene), as scanplan scan does: x1,y1;x2,y2;... | rect:... | @file");
  sub->add_option("--reach-from", args->reach_from,
                  "Take-off point x,y,z: a coverable sample needs a candidate position a flight "
                  "from there reaches with --clearance, inside the ROI grown by 2 clearances + "
                  "5 m (scanplan scan's figure; needs --roi)");
  sub->add_flag("--json", args->json, "Print JSON instead of the summary line");
  return {.name = "eval coverage",
          .app = sub,
          .run = NamingFlags([args] { return RunCoverage(*args); }, EvalCoverageFlagNames())};
}

// ---- eval recon

struct ReconArgs {
  std::string scene;
  std::string model;
  std::string mesh;
  std::string points;
  std::string thresholds;
  double spacing_m = 0.1;
  uint64_t seed = 1;
  bool json = false;
};

StatusOr<std::vector<double>> ParseThresholds(const std::string& text) {
  std::vector<double> thresholds;
  size_t start = 0;
  while (true) {
    const size_t comma = text.find(',', start);
    const std::string_view item =
        std::string_view(text).substr(start, comma == std::string::npos ? comma : comma - start);
    ASSIGN_OR_RETURN(const double value, ParseNumber(item, "--thresholds"));
    thresholds.push_back(value);
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return thresholds;
}

Status RunRecon(const ReconArgs& args) {
  const int given = !args.model.empty() + !args.mesh.empty() + !args.points.empty();
  if (given != 1) {
    return InvalidArgumentError(fmt::format(
        "give exactly one reconstruction: --model COLMAP_MODEL, --mesh MESH or --points PLY ({} "
        "given)",
        given));
  }
  ReconMetricsOptions options;
  if (!args.thresholds.empty()) {
    ASSIGN_OR_RETURN(options.thresholds_m, ParseThresholds(args.thresholds));
  }
  ASSIGN_OR_RETURN(options.sampling.density_per_m2, DensityFromSpacing(args.spacing_m));
  options.sampling.seed = args.seed;
  if (Status status = options.Check(); !status.ok()) {
    return status.WithContext(args.thresholds.empty() ? "options" : "--thresholds");
  }
  ASSIGN_OR_RETURN(const TriangleMesh truth, ReadScene(args.scene, "--scene"));
  const Timer timer;
  std::string kind;
  StatusOr<ReconMetrics> metrics = InternalError("no reconstruction evaluated");
  if (!args.model.empty()) {
    kind = "model";
    StatusOr<ColmapModel> model = ReadColmapModel(args.model);
    if (!model.ok()) return model.status().WithContext("--model");
    metrics = EvaluatePoints(truth, ModelPointPositions(*model), options);
    if (!metrics.ok()) return metrics.status().WithContext("--model " + args.model);
  } else if (!args.points.empty()) {
    kind = "cloud";
    StatusOr<PointCloud> cloud = ReadPointCloud(args.points);
    if (!cloud.ok()) return cloud.status().WithContext("--points");
    metrics = EvaluatePoints(truth, cloud->positions, options);
    if (!metrics.ok()) return metrics.status().WithContext("--points " + args.points);
  } else {
    kind = "mesh";
    StatusOr<TriangleMesh> mesh = ReadMesh(args.mesh, {.skip_textures = true});
    if (!mesh.ok()) return mesh.status().WithContext("--mesh");
    metrics = EvaluateMesh(truth, *mesh, options);
    if (!metrics.ok()) return metrics.status().WithContext("--mesh " + args.mesh);
  }
  const double seconds = timer.ElapsedSeconds();
  const ReconMetrics& m = *metrics;
  if (args.json) {
    ordered_json json = {{"scene", args.scene},
                         {"reconstruction", args.model + args.mesh + args.points},
                         {"kind", kind}};
    json.update(ReconMetricsJson(m));
    json["seconds"] = seconds;
    std::printf("%s\n", JsonText(json, 2).c_str());
  } else {
    std::string per_threshold;
    for (size_t k = 0; k < m.thresholds_m.size(); ++k) {
      per_threshold += fmt::format("{}{:g} m {:.1f} %", k ? ", " : "", m.thresholds_m[k],
                                   100.0 * m.completeness[k]);
    }
    std::printf(
        "%s\n",
        fmt::format("eval recon: accuracy mean {:.4f} m, median {:.4f} m, p90 {:.4f} m, "
                    "std {:.4f} m ({} {}); completeness {} ({} truth samples); "
                    "{:.2f} s",
                    m.accuracy_m.mean, m.accuracy_m.median, m.accuracy_m.p90, m.accuracy_m.stddev,
                    m.num_reconstruction_points, kind == "mesh" ? "mesh samples" : kind + " points",
                    per_threshold, m.num_truth_samples, seconds)
            .c_str());
  }
  return OkStatus();
}

Command AddEvalRecon(CLI::App& eval) {
  CLI::App* sub = eval.add_subcommand(
      "recon", "Accuracy and completeness of a reconstruction against a ground-truth mesh");
  auto args = std::make_shared<ReconArgs>();
  sub->add_option("--scene", args->scene, "Ground-truth mesh (ENU metres)")->required();
  sub->add_option("--model", args->model, "COLMAP model folder: its 3D points");
  sub->add_option("--mesh", args->mesh, "Reconstructed mesh");
  sub->add_option("--points", args->points, "Reconstructed point cloud (PLY)");
  sub->add_option("--thresholds", args->thresholds,
                  "Completeness distances, m, ascending: a,b,c (default 0.02,0.05,0.1,0.2)");
  sub->add_option("--spacing", args->spacing_m, "Spacing of the surface samples, m")
      ->capture_default_str();
  sub->add_option("--seed", args->seed, "Seed of the surface samples")->capture_default_str();
  sub->add_flag("--json", args->json, "Print JSON instead of the summary line");
  return {.name = "eval recon", .app = sub, .run = [args] { return RunRecon(*args); }};
}

}  // namespace

Command RegisterEval(CLI::App& app) {
  CLI::App* eval = app.add_subcommand(
      "eval", "Measure coverage and reconstruction quality against a ground-truth mesh");
  eval->require_subcommand(1);
  auto subcommands = std::make_shared<std::vector<Command>>();
  subcommands->push_back(AddEvalCoverage(*eval));
  subcommands->push_back(AddEvalRecon(*eval));
  return {.name = "eval", .app = eval, .run = [subcommands]() -> Status {
            for (const Command& sub : *subcommands) {
              if (sub.app->parsed()) return sub.run();
            }
            return InvalidArgumentError("eval: no subcommand given; see scanplan eval --help");
          }};
}

}  // namespace scanplan::cli
