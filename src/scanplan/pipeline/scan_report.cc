#include "scanplan/pipeline/scan_report.h"

#include <fmt/format.h>

#include <algorithm>
#include <fstream>
#include <limits>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "scanplan/eval/coverage.h"
#include "scanplan/eval/figures.h"
#include "scanplan/io/colmap_model.h"
#include "scanplan/io/image_io.h"
#include "scanplan/io/mission.h"
#include "scanplan/util/file_util.h"

namespace scanplan {
namespace {

namespace fs = std::filesystem;

// Distinct colours for the iterations' flights (display RGB).
Eigen::Vector3f IterationColor(int iteration) {
  static const Eigen::Vector3f kColors[] = {{0.10f, 0.45f, 0.85f}, {0.90f, 0.35f, 0.05f},
                                            {0.60f, 0.10f, 0.75f}, {0.05f, 0.65f, 0.55f},
                                            {0.85f, 0.10f, 0.35f}, {0.45f, 0.45f, 0.05f}};
  return kColors[iteration % 6];
}

// The part of the scene the report frames: the ROI's rectangle over the
// height of the scene's vertices inside it.
Eigen::AlignedBox3d SceneBox(const TriangleMesh& scene, const Polygon2d& roi) {
  Eigen::AlignedBox3d box;
  for (const Eigen::Vector3d& p : scene.positions) {
    if (Contains(roi, p.head<2>())) box.extend(p);
  }
  if (box.isEmpty()) box = scene.BoundingBox();
  return box;
}

// The scan's coverage figure (pipeline/scan_coverage.h) of the photos of
// `poses`.
StatusOr<CoverageResult> CoverageOf(const ScanCoverage& coverage, const fs::path& poses) {
  ASSIGN_OR_RETURN(const ColmapModel model, ReadColmapModel(poses));
  ASSIGN_OR_RETURN(const std::vector<CoverageView> views, CoverageViewsFromModel(model));
  return coverage.Measure(views);
}

Status WriteFigure(const Image& image, const fs::path& path) {
  return WriteImageAtomically(image, path);
}

// Renders the scene coloured by `coverage` from the given views.
Status CoverageFigures(const CoverageResult& coverage, const Eigen::AlignedBox3d& box,
                       const std::string& caption, const fs::path& dir,
                       const std::vector<std::pair<std::string, FigureViewOptions>>& views,
                       const TriangleMesh& scene) {
  ASSIGN_OR_RETURN(TriangleMesh colored, ColorByCoverage(scene, coverage));
  ASSIGN_OR_RETURN(const std::unique_ptr<Renderer> renderer,
                   Renderer::Create(std::move(colored), RenderOptions{.samples_per_axis = 2}));
  const std::vector<LegendEntry> legend = CoverageLegend(coverage);
  for (const auto& [name, view] : views) {
    ASSIGN_OR_RETURN(const Image image,
                     RenderFigureView(*renderer, box, {}, caption, legend, view));
    RETURN_IF_ERROR(WriteFigure(image, dir / name));
  }
  return OkStatus();
}

std::string Percent(double fraction) { return fmt::format("{:.1f}", 100.0 * fraction); }
// "–" for a figure that does not apply (NaN).
std::string PercentOrDash(double fraction) {
  return std::isnan(fraction) ? std::string("–") : Percent(fraction);
}
std::string NumberOrDash(double value, int decimals) {
  return std::isnan(value) ? std::string("–") : fmt::format("{:.{}f}", value, decimals);
}

// What was missed, by material of the ground truth (the castle's ground
// against its walls), the most uncovered area first; with the
// QGroundControl-like capture's share beside it where its eval.json has
// the split. Empty without rows.
std::string MaterialTable(std::vector<MaterialCoverage> rows, int iteration,
                          const ScanIteration* baseline) {
  if (rows.empty()) return "";
  std::map<std::string, double> baseline_share;
  if (baseline != nullptr) {
    const nlohmann::ordered_json& coverage =
        baseline->json.value("coverage", nlohmann::ordered_json());
    if (coverage.contains("materials") && coverage.at("materials").is_array()) {
      for (const nlohmann::ordered_json& row : coverage.at("materials")) {
        if (row.contains("material") && row.contains("covered_of_coverable") &&
            row.at("covered_of_coverable").is_number()) {
          baseline_share[row.at("material").get<std::string>()] =
              row.at("covered_of_coverable").get<double>();
        }
      }
    }
  }
  std::stable_sort(
      rows.begin(), rows.end(), [](const MaterialCoverage& a, const MaterialCoverage& b) {
        return a.coverable_area_m2 - a.covered_area_m2 > b.coverable_area_m2 - b.covered_area_m2;
      });
  std::string md = fmt::format(
      "## What was missed, by material\n\nAfter iteration {}, per material of the ground truth "
      "in the ROI, the most coverable area not covered first{}.\n\n"
      "| material | coverable (m²) | covered % | not covered (m²) |{}\n"
      "|---|---:|---:|---:|{}\n",
      iteration, baseline_share.empty() ? "" : ", with the QGroundControl-like capture beside it",
      baseline_share.empty() ? "" : " QGroundControl-like covered % |",
      baseline_share.empty() ? "" : "---:|");
  for (const MaterialCoverage& row : rows) {
    if (row.num_coverable == 0) continue;
    std::string extra;
    if (!baseline_share.empty()) {
      const auto found = baseline_share.find(row.material);
      extra = found == baseline_share.end() ? " – |" : fmt::format(" {} |", Percent(found->second));
    }
    md += fmt::format("| {} | {:.1f} | {} | {:.1f} |{}\n", row.material, row.coverable_area_m2,
                      Percent(row.covered_of_coverable),
                      row.coverable_area_m2 - row.covered_area_m2, extra);
  }
  return md + "\n";
}

}  // namespace

// The stages of the views and plan steps per iteration (times.json's
// "NN/views/<stage>" and "NN/plan/<stage>"), empty when none were recorded.
std::string PlanningStagesTable(const fs::path& work) {
  std::ifstream in(work / "times.json");
  if (!in) return "";
  nlohmann::ordered_json times;
  try {
    times = nlohmann::ordered_json::parse(in);
  } catch (const nlohmann::ordered_json::exception&) {
    return "";
  }
  if (!times.is_object()) return "";
  // iteration -> ("views/selection" -> seconds), in the file's order.
  std::map<std::string, std::vector<std::pair<std::string, double>>> rows;
  std::vector<std::string> columns;
  for (const auto& [key, value] : times.items()) {
    const size_t first = key.find('/');
    if (first == std::string::npos || key.find('/', first + 1) == std::string::npos) continue;
    const std::string stage = key.substr(first + 1);
    if (stage.find("selection/") != std::string::npos || !value.is_number()) continue;
    rows[key.substr(0, first)].emplace_back(stage, value.get<double>());
    if (std::find(columns.begin(), columns.end(), stage) == columns.end()) columns.push_back(stage);
  }
  if (rows.empty()) return "";
  std::string md =
      "\nStages of views and plan (seconds; setup: reading the model and building "
      "the obstacles, the free space and the flight zone, once per iteration):\n\n"
      "| iteration |";
  for (const std::string& c : columns) md += " " + c + " |";
  md += "\n|---:|";
  for (size_t k = 0; k < columns.size(); ++k) md += "---:|";
  md += "\n";
  for (const auto& [iteration, stages] : rows) {
    md += "| " + iteration + " |";
    for (const std::string& c : columns) {
      const auto found =
          std::find_if(stages.begin(), stages.end(), [&](const auto& s) { return s.first == c; });
      md += found == stages.end() ? " |" : fmt::format(" {:.2f} |", found->second);
    }
    md += "\n";
  }
  return md;
}

// The strong baseline's sweep and what it says against the loop, at equal
// coverage (photos and flight minutes, the survey's included for the loop).
std::string StrongBaselineSection(const ScanResult& result) {
  if (result.baseline_pro_sweep.empty()) return "";
  const ScanIteration& loop = result.per_iteration.back();
  double loop_time_s = 0.0;
  for (const ScanIteration& it : result.per_iteration) loop_time_s += it.time_s;
  std::string md =
      "## Against a strong baseline\n\n"
      "What a professional flies without scanplan at the target GSD with the same camera: a "
      "nadir grid and four 45 degree oblique passes (DJI Smart Oblique, Pix4D's double grid) "
      "following the surface at the GSD's distance (terrain follow over the survey's model), "
      "and structure-scan rings at that distance from the structure's footprint, swept in "
      "density (the overlaps' gaps divided by it, the rings' photos times it) until it covers "
      "as much as the loop or takes 4 times the loop's photos. Measured on its planned poses "
      "(not flown or reconstructed); flight time by the same model as the loop's, the survey "
      "included for the loop.\n\n"
      "| density | photos | flights | time (min) | covered % | min clearance (m) |\n"
      "|---:|---:|---:|---:|---:|---:|\n";
  const ScanResult::ProPoint* enough = nullptr;
  for (const ScanResult::ProPoint& p : result.baseline_pro_sweep) {
    md += fmt::format("| {:g} | {} | {} | {:.1f} | {} | {:.2f} |\n", p.density, p.photos, p.flights,
                      p.time_s / 60.0, Percent(p.covered_of_coverable), p.min_clearance_m);
    if (enough == nullptr && p.covered_of_coverable >= loop.covered_of_coverable) enough = &p;
  }
  md += fmt::format("| **scanplan** | **{}** | | **{:.1f}** | **{}** | |\n\n", loop.total_photos,
                    loop_time_s / 60.0, Percent(loop.covered_of_coverable));
  double closest = std::numeric_limits<double>::infinity();
  for (const ScanResult::ProPoint& p : result.baseline_pro_sweep) {
    closest = std::min(closest, p.min_clearance_m);
  }
  if (closest < 1.0) {
    md += fmt::format(
        "Its flights come within {:.2f} m of the ground truth: following a sparse model's "
        "surface, legs cut across edges it lacks; the simulator would refuse them.\n\n",
        closest);
  }
  if (enough == nullptr) {
    const ScanResult::ProPoint& last = result.baseline_pro_sweep.back();
    md += fmt::format(
        "With {} photos and {:.1f} minutes (its densest) it covers {} %, less than the loop's {} "
        "% with {} photos and {:.1f} minutes.\n\n",
        last.photos, last.time_s / 60.0, Percent(last.covered_of_coverable),
        Percent(loop.covered_of_coverable), loop.total_photos, loop_time_s / 60.0);
  } else {
    const bool fewer_photos = enough->photos < loop.total_photos;
    const bool less_time = enough->time_s < loop_time_s;
    md += fmt::format(
        "It reaches the loop's {} % with {} photos and {:.1f} minutes: {:.1f} times the loop's "
        "photos and {:.1f} times its flight time.{}\n\n",
        Percent(loop.covered_of_coverable), enough->photos, enough->time_s / 60.0,
        static_cast<double>(enough->photos) / loop.total_photos, enough->time_s / loop_time_s,
        fewer_photos || less_time
            ? fmt::format(" **The strong baseline needs {} than the loop for the same coverage.**",
                          fewer_photos && less_time ? "fewer photos and less flight time"
                          : fewer_photos            ? "fewer photos"
                                                    : "less flight time")
            : "");
  }
  return md;
}

Status WriteScanReport(const ScanOptions& options, const ScanResult& result, const fs::path& work,
                       const Renderer& renderer, const ScanCoverage& coverage) {
  if (result.per_iteration.empty()) {
    return FailedPreconditionError(
        fmt::format("{}: no iteration finished, nothing to report", work.string()));
  }
  const fs::path figures = work / "figures";
  std::error_code error;
  fs::create_directories(figures, error);
  if (error) {
    return InternalError(fmt::format("{}: cannot create: {}", figures.string(), error.message()));
  }
  const TriangleMesh& scene = renderer.scene();
  const TriangleMesh& part = coverage.truth_in_roi();
  const Eigen::AlignedBox3d box = SceneBox(scene, options.roi);
  const int last = result.per_iteration.back().iteration;

  // ---- Coverage figures: after the survey, and after the last iteration.
  FigureViewOptions se{.azimuth_deg = 135.0, .elevation_deg = 35.0};
  FigureViewOptions nw{.azimuth_deg = 315.0, .elevation_deg = 35.0};
  FigureViewOptions top{.azimuth_deg = 0.0, .elevation_deg = 90.0};
  {
    ASSIGN_OR_RETURN(const CoverageResult survey,
                     CoverageOf(coverage, ScanIterationDir(work, 0) / "poses"));
    RETURN_IF_ERROR(CoverageFigures(
        survey, box,
        fmt::format("after the survey: {} photos", result.per_iteration[0].total_photos), figures,
        {{"coverage_survey.png", se}}, part));
  }
  std::vector<MaterialCoverage> by_material;
  if (last > 0) {
    ASSIGN_OR_RETURN(const CoverageResult final_coverage,
                     CoverageOf(coverage, ScanIterationDir(work, last) / "poses"));
    by_material = CoverageByMaterial(final_coverage, part);
    RETURN_IF_ERROR(CoverageFigures(final_coverage, box,
                                    fmt::format("after iteration {}: {} photos", last,
                                                result.per_iteration.back().total_photos),
                                    figures,
                                    {{"coverage_final_se.png", se},
                                     {"coverage_final_nw.png", nw},
                                     {"coverage_final_top.png", top}},
                                    part));
  }

  // ---- Flight paths per iteration over the textured scene.
  std::vector<Polyline3d> lines;
  std::vector<LegendEntry> flight_legend;
  Eigen::AlignedBox3d flight_box = box;
  for (const ScanIteration& it : result.per_iteration) {
    ASSIGN_OR_RETURN(const Mission mission,
                     ReadMission(ScanIterationDir(work, it.iteration) / "mission.json"));
    const Eigen::Vector3f color = IterationColor(it.iteration);
    for (const Flight& flight : mission.flights) {
      Polyline3d line{.color = color, .width_px = 2.0f};
      line.points.push_back(mission.home_in_enu);
      for (const Waypoint& w : flight.waypoints) line.points.push_back(w.position_in_enu);
      line.points.push_back(mission.home_in_enu);
      for (const Eigen::Vector3d& p : line.points) flight_box.extend(p);
      lines.push_back(std::move(line));
    }
    flight_legend.push_back({.label = it.iteration == 0
                                          ? fmt::format("survey: {} photos", it.new_photos)
                                          : fmt::format("iteration {}: {} photos, {:.0f} m",
                                                        it.iteration, it.new_photos, it.length_m),
                             .color = color});
  }
  for (const auto& [name, view] : std::vector<std::pair<std::string, FigureViewOptions>>{
           {"flights_top.png", top}, {"flights_oblique.png", se}}) {
    ASSIGN_OR_RETURN(const Image image,
                     RenderFigureView(renderer, flight_box, lines, "flights", flight_legend, view));
    RETURN_IF_ERROR(WriteFigure(image, figures / name));
  }

  // ---- Coverage against iteration.
  ChartSeries covered{.name = "covered (>= 2 views, baseline)", .color = {0.1f, 0.6f, 0.2f}};
  ChartSeries single{.name = "single-view (FC-Planner's count)", .color = {0.2f, 0.4f, 0.9f}};
  ChartSeries seen{.name = "seen by >= 1 view", .color = {0.9f, 0.6f, 0.1f}};
  for (const ScanIteration& it : result.per_iteration) {
    for (ChartSeries* s : {&covered, &single, &seen}) s->x.push_back(it.iteration);
    covered.y.push_back(100.0 * it.covered_of_coverable);
    single.y.push_back(100.0 * it.single_view_of_coverable);
    seen.y.push_back(100.0 * it.seen_of_coverable);
  }
  std::vector<ChartSeries> series = {covered, seen, single};
  const double first_x = result.per_iteration.front().iteration;
  const double last_x = result.per_iteration.back().iteration;
  series.push_back({.name = fmt::format("target {:g} %", 100.0 * options.target_coverage),
                    .x = {first_x, last_x},
                    .y = {100.0 * options.target_coverage, 100.0 * options.target_coverage},
                    .color = {0.6f, 0.6f, 0.6f}});
  if (result.baseline_qgc) {
    series.push_back({.name = "QGroundControl-like, covered",
                      .x = {last_x},
                      .y = {100.0 * result.baseline_qgc->covered_of_coverable},
                      .color = {0.85f, 0.1f, 0.1f}});
  }
  ASSIGN_OR_RETURN(const Image chart,
                   LineChart(series, LineChartOptions{.title = "Coverage of the coverable surface",
                                                      .x_label = "iteration (0 = survey)",
                                                      .y_label = "% of coverable surface"}));
  RETURN_IF_ERROR(WriteFigure(chart, figures / "coverage_vs_iteration.png"));

  // ---- report.md
  std::string md = fmt::format("# Scan report: {}\n\n", options.scene.filename().string());
  const ScanIteration& final_it = result.per_iteration.back();
  md += fmt::format(
      "{} photos in {} iteration{} after the survey; stopped: {}. Coverage of the coverable "
      "surface at {:g} m/px: **{} %** (target {} %). Method: {}{}; views up to {:g} degrees "
      "from a target's normal{}.\n\n",
      result.photos, result.iterations, result.iterations == 1 ? "" : "s",
      StopReasonName(result.stopped), options.target_gsd_m_per_px,
      Percent(final_it.covered_of_coverable), Percent(options.target_coverage),
      ScanMethodName(options.method),
      options.uncovered_targets ? "; targets: the preview's large triangles and those not covered"
                                : "",
      options.practical_angle_deg,
      options.EffectiveWideAngleDeg() > options.practical_angle_deg
          ? fmt::format(", {:g} for a target with fewer than two flyable views there",
                        options.EffectiveWideAngleDeg())
          : "");
  md += fmt::format("Survey: a nadir lawn-mower{}{}.\n\n",
                    options.survey.oblique
                        ? fmt::format(" and four oblique passes (gimbal {:g} degrees, "
                                      "looking N, E, S and W)",
                                      options.survey.oblique_pitch_deg)
                        : "",
                    options.survey.altitude_m
                        ? fmt::format(" at {:g} m", *options.survey.altitude_m)
                        : fmt::format(" at {:g} m/px", options.survey.gsd_m_per_px.value_or(0.0)));
  md += "## Iterations\n\n";
  md +=
      "| iteration | new photos | photos | flights | length (m) | time (min) | min clearance to "
      "truth (m) | predicted % | covered % | single-view % | seen % | E | flight min per 100 "
      "m² | COLMAP s per photo | points | accuracy median (cm) | completeness 10 cm % |\n";
  md += "|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n";
  for (const ScanIteration& it : result.per_iteration) {
    md += fmt::format(
        "| {} | {} | {} | {} | {:.0f} | {:.1f} | {:.2f} | {} | {} | {} | {} | {} | {} | {} | {} | "
        "{:.2f} | {} |\n",
        it.iteration, it.new_photos, it.total_photos, it.flights, it.length_m, it.time_s / 60.0,
        it.min_clearance_m, PercentOrDash(it.predicted_covered_of_coverable),
        Percent(it.covered_of_coverable), Percent(it.single_view_of_coverable),
        Percent(it.seen_of_coverable), NumberOrDash(it.efficiency, 2),
        NumberOrDash(it.flight_min_per_100m2, 2), NumberOrDash(it.colmap_s_per_photo, 2), it.points,
        100.0 * it.accuracy_median_m, Percent(it.completeness_10cm));
  }
  for (const ScanIteration& it : result.per_iteration) {
    if (it.unseen_targets > 0) {
      md += fmt::format(
          "\nIteration {}: {} target{} ({:.1f} m²) no candidate view could see (listed in "
          "`iter_{:02d}/views.json`, `unseen_targets`).\n",
          it.iteration, it.unseen_targets, it.unseen_targets == 1 ? "" : "s", it.unseen_area_m2,
          it.iteration);
    }
  }
  md +=
      "\nPredicted: the coverage the iteration's views expected, of the preview mesh the "
      "views were planned on (in the ROI), by the photos so far and the views, measured the "
      "way the covered figure is measured on the ground truth. E: the photos after the survey "
      "times one photo's footprint at the target GSD, over twice the covered area (1 is a "
      "perfect tiling of two views; DESIGN.md). Flight minutes: every flight so far, the "
      "survey's included. COLMAP seconds: the reconstruction step over the iteration's new "
      "photos.\n"
      "\nCovered: seen by at least two photos at the target GSD, within 60 degrees of the "
      "surface normal, unoccluded, with at least 5 degrees between them (DESIGN.md, \"What is "
      "measured\"), as a share of the coverable surface: what a camera at the GSD's distance, "
      "keeping the clearance, could see from a position a flight from home reaches. "
      "Single-view: inside one photo's frustum and range. Accuracy: the sparse "
      "points' distance to the ground truth; completeness: ground-truth samples within 10 cm "
      "of the preview mesh.\n\n";
  md += MaterialTable(by_material, last, result.baseline_qgc ? &*result.baseline_qgc : nullptr);
  if (result.baseline_qgc || result.thesis) {
    // Side by side, totals of every flight including the survey.
    struct Row {
      std::string name;
      int photos = 0, flights = 0;
      double length_m = 0.0, time_s = 0.0;
      double min_clearance_m = std::numeric_limits<double>::infinity();
      const ScanIteration* last = nullptr;
    };
    auto loop_row = [](std::string name, const std::vector<ScanIteration>& iterations) {
      Row row{.name = std::move(name), .last = &iterations.back()};
      row.photos = iterations.back().total_photos;
      for (const ScanIteration& it : iterations) {
        row.flights += it.flights;
        row.length_m += it.length_m;
        row.time_s += it.time_s;
        row.min_clearance_m = std::min(row.min_clearance_m, it.min_clearance_m);
      }
      return row;
    };
    std::vector<Row> rows = {loop_row(fmt::format("scanplan ({})", ScanMethodName(options.method)),
                                      result.per_iteration)};
    if (result.thesis) {
      rows.push_back(
          loop_row(fmt::format("thesis method ({} iteration{})", result.thesis->iterations,
                               result.thesis->iterations == 1 ? "" : "s"),
                   result.thesis->per_iteration));
    }
    if (result.baseline_qgc) {
      const ScanIteration& q = *result.baseline_qgc;
      const ScanIteration& s0 = result.per_iteration.front();
      rows.push_back({.name = "QGroundControl-like",
                      .photos = q.total_photos,
                      .flights = s0.flights + q.flights,
                      .length_m = s0.length_m + q.length_m,
                      .time_s = s0.time_s + q.time_s,
                      .min_clearance_m = std::min(s0.min_clearance_m, q.min_clearance_m),
                      .last = &q});
    }
    // Only the captures in the table are described.
    md += "## Against other captures\n\n";
    if (result.thesis) {
      md +=
          "Thesis method: the same loop with the thesis's own choices (random view pairs per "
          "cluster, A* legs, the MST tour), from the same survey. ";
    }
    if (result.baseline_qgc) {
      md +=
          "QGroundControl-like: the same survey, then a Structure Scan (rings around the "
          "structure's footprint at the target GSD's distance, camera level, bottom to top) with "
          "at most as many photos as the loop took after its survey. ";
    }
    md += "All figures include the survey.\n\n";
    md +=
        "| capture | photos | flights | length (m) | time (min) | min clearance (m) | covered % "
        "| single-view % | points | accuracy median (cm) | completeness 10 cm % |\n"
        "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n";
    bool any_unreconstructed = false;
    for (const Row& r : rows) {
      const ScanIteration& it = *r.last;
      any_unreconstructed |= !it.reconstructed;
      md += fmt::format("| {} | {} | {} | {:.0f} | {:.1f} | {:.2f} | {} | {} | {} |\n", r.name,
                        r.photos, r.flights, r.length_m, r.time_s / 60.0, r.min_clearance_m,
                        Percent(it.covered_of_coverable), Percent(it.single_view_of_coverable),
                        it.reconstructed ? fmt::format("{} | {:.2f} | {}", it.points,
                                                       100.0 * it.accuracy_median_m,
                                                       Percent(it.completeness_10cm))
                                         : std::string("not reconstructed | – | –"));
    }
    md += "\n";
    if (any_unreconstructed) {
      md +=
          "Not reconstructed (`scanplan scan --no-baseline-recon`): that capture's photos were "
          "rendered and its coverage measured from their true poses, as every row's is, but "
          "COLMAP was not run on them, so it has no points, accuracy or completeness.\n\n";
    }
    if (!result.baseline_qgc_sweep.empty()) {
      md +=
          "The QGroundControl-like capture planned for more photos (1 to 4 times the rings), "
          "measured on its planned poses only: the simulator flies a waypoint's pose exactly, "
          "so these are its photos' poses, but they were not rendered or reconstructed.\n\n"
          "| photos | covered % | min clearance (m) |\n|---:|---:|---:|\n";
      const ScanResult::BaselinePoint* enough = nullptr;
      const ScanResult::BaselinePoint* previous = nullptr;
      for (const ScanResult::BaselinePoint& p : result.baseline_qgc_sweep) {
        // Rings come in whole numbers: a larger budget can give the same
        // pattern (the boat: 3 and 4 times both give 500 photos); it is
        // listed once.
        if (previous != nullptr && previous->photos == p.photos) continue;
        previous = &p;
        md += fmt::format("| {} | {} | {:.2f} |\n", p.photos, Percent(p.covered_of_coverable),
                          p.min_clearance_m);
        if (enough == nullptr && p.covered_of_coverable >= final_it.covered_of_coverable) {
          enough = &p;
        }
      }
      md +=
          enough == nullptr
              ? fmt::format(
                    "\nWith {} photos (the most tried) it still covers less than the loop's "
                    "{} % with {}.\n\n",
                    result.baseline_qgc_sweep.back().photos, Percent(final_it.covered_of_coverable),
                    final_it.total_photos)
              : fmt::format("\nIt needs {} photos to reach the loop's {} % (the loop took {}).\n\n",
                            enough->photos, Percent(final_it.covered_of_coverable),
                            final_it.total_photos);
    }
    if (result.baseline_qgc && result.baseline_qgc->min_clearance_m < 1.0) {
      md += fmt::format(
          "**The Structure Scan's rings came within {:.2f} m of the ground truth** (less than "
          "the 1 m the loop's flights keep): it trusts the polygon drawn around the "
          "structure.\n\n",
          result.baseline_qgc->min_clearance_m);
    }
  }
  md += StrongBaselineSection(result);
  for (const auto& [what, error] : {std::pair<const char*, const Status*>{
                                        "The QGroundControl-like baseline", &result.baseline_error},
                                    {"The strong baseline", &result.baseline_pro_error},
                                    {"The thesis method's loop", &result.thesis_error}}) {
    if (!error->ok()) md += fmt::format("**{} failed:** {}\n\n", what, error->ToString());
  }
  md += "## Figures\n\n";
  md += "![coverage against iteration](figures/coverage_vs_iteration.png)\n\n";
  md +=
      "Ground truth coloured by coverage (green covered, yellow one view or no baseline, red "
      "unseen, grey uncoverable):\n\n";
  md += "![after the survey](figures/coverage_survey.png)\n";
  if (last > 0) {
    md +=
        "![final, from the south-east](figures/coverage_final_se.png)\n"
        "![final, from the north-west](figures/coverage_final_nw.png)\n"
        "![final, from above](figures/coverage_final_top.png)\n";
  }
  md +=
      "\nFlights, one colour per iteration:\n\n"
      "![flights from above](figures/flights_top.png)\n"
      "![flights, oblique](figures/flights_oblique.png)\n\n";
  // Seconds per step per iteration, as the thesis's chapter 4 tables.
  const std::vector<std::string> steps = {"survey", "views", "predict", "plan",
                                          "fly",    "eval",  "recon"};
  std::map<std::pair<int, std::string>, double> seconds;
  for (const ScanStepTime& t : result.times) seconds[{t.iteration, t.step}] += t.seconds;
  md += "## Time per step (seconds)\n\n| iteration |";
  for (const std::string& s : steps) md += " " + s + " |";
  md += " total |\n|---:|";
  for (size_t k = 0; k <= steps.size(); ++k) md += "---:|";
  md += "\n";
  // One row: the seconds of `iteration`'s steps (-1: the baseline).
  auto row = [&](const std::string& label, int iteration) {
    md += "| " + label + " |";
    double total = 0.0;
    for (const std::string& s : steps) {
      const auto found = seconds.find({iteration, s});
      if (found == seconds.end()) {
        md += " |";
      } else {
        md += fmt::format(" {:.1f} |", found->second);
        total += found->second;
      }
    }
    md += fmt::format(" {:.1f} |\n", total);
  };
  for (const ScanIteration& it : result.per_iteration)
    row(std::to_string(it.iteration), it.iteration);
  if (result.baseline_qgc) row("QGroundControl-like", -1);
  md += PlanningStagesTable(work);
  md +=
      "\nPredict = the coverage the views expect of the preview; fly = rendering the photos "
      "and checking every segment against the ground truth; "
      "eval = the coverage figure; recon = COLMAP (features, matching, triangulation) and the "
      "preview mesh.\n";
  return WriteFileAtomically(work / "report.md", md);
}

}  // namespace scanplan
