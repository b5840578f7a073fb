#include "scanplan/pipeline/scan_loop.h"

#include <fmt/format.h>

#include <algorithm>
#include <memory>
#include <nlohmann/json.hpp>
#include <system_error>
#include <utility>

#include "scanplan/geometry/polygon.h"
#include "scanplan/geometry/raycaster.h"
#include "scanplan/io/json_fields.h"
#include "scanplan/io/mesh_io.h"
#include "scanplan/pipeline/scan_compare.h"
#include "scanplan/pipeline/scan_report.h"
#include "scanplan/sim/renderer.h"
#include "scanplan/util/file_util.h"
#include "scanplan/util/folder_lock.h"

namespace scanplan {
namespace {

namespace fs = std::filesystem;
using nlohmann::ordered_json;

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
      {"stopped", StopReasonName(result.stopped)},
      {"per_iteration", iterations},
      {"baseline_qgc", result.baseline_qgc ? result.baseline_qgc->json : ordered_json(nullptr)},
      {"times", times}};
}

}  // namespace

Status PrepareScanFolder(const ScanOptions& options, const fs::path& work) {
  std::error_code error;
  fs::create_directories(work, error);
  if (error) {
    return InternalError(fmt::format("{}: cannot create: {}", work.string(), error.message()));
  }
  const fs::path path = work / "scan.json";
  if (fs::exists(path)) {
    ASSIGN_OR_RETURN(const ScanOptions started, ReadScanOptions(work));
    RETURN_IF_ERROR(CheckResumable(started, options, path));
  }
  // Written again on resume: what may change (max_iterations, ...) is as
  // this run has it.
  return WriteFileAtomically(path, JsonText(ScanOptionsToJson(options), 2) + "\n");
}

Status WriteScanResult(const ScanResult& result, const fs::path& work) {
  return WriteFileAtomically(work / "report.json", JsonText(ResultJson(result), 2) + "\n");
}

Status RunScanLoop(ScanSteps& steps) {
  const ScanOptions& options = steps.options();
  ScanResult& result = steps.result();
  result.stopped = StopReason::kMaxIterations;
  for (int it = 0; it <= options.max_iterations; ++it) {
    steps.StartStep();
    if (it == 0) {
      RETURN_IF_ERROR(steps.Survey());
    } else {
      ASSIGN_OR_RETURN(const bool any_views, steps.Views(it));
      if (!any_views) {
        result.stopped = StopReason::kNoViews;
        break;
      }
      RETURN_IF_ERROR(steps.Plan(it));
    }
    RETURN_IF_ERROR(steps.Fly(it));
    RETURN_IF_ERROR(steps.Evaluate(it, steps.Dir(it), steps.all_poses()));
    RETURN_IF_ERROR(steps.Recon(it, steps.Dir(it), steps.all_poses(), steps.work() / "photos",
                                steps.work() / "database.db"));
    const int previous = it == 0 ? 0 : result.per_iteration.back().total_photos;
    ASSIGN_OR_RETURN(ScanIteration report,
                     steps.Report(it, steps.Dir(it), steps.all_poses(), result.photos - previous));
    result.per_iteration.push_back(std::move(report));
    result.iterations = it;
    const double coverage = result.per_iteration.back().covered_of_coverable;
    if (coverage >= options.target_coverage) {
      result.stopped = StopReason::kTargetCoverage;
      break;
    }
    // The surface this iteration newly covered, as a share of the
    // coverable: the covered share itself can fall, as new photos show
    // surface the candidate positions had missed (eval/coverage.h,
    // coverable_only_by_views); the temple's iteration 2 covered 166 more
    // samples and its share fell from 94.81 to 94.25 %.
    if (it > 0) {
      const ScanIteration& before = result.per_iteration[it - 1];
      const ScanIteration& now = result.per_iteration.back();
      const double gain =
          now.coverable_area_m2 > 0.0
              ? (now.covered_area_m2 - before.covered_area_m2) / now.coverable_area_m2
              : 0.0;
      if (gain < options.min_coverage_gain) {
        result.stopped = StopReason::kCoverageStalled;
        break;
      }
    }
  }
  return OkStatus();
}

StatusOr<ScanResult> RunScan(const ScanOptions& options, const fs::path& work) {
  RETURN_IF_ERROR(options.Check());
  ASSIGN_OR_RETURN(TriangleMesh scene_mesh, ReadMesh(options.scene));
  ASSIGN_OR_RETURN(const std::unique_ptr<Renderer> renderer,
                   Renderer::Create(std::move(scene_mesh), RenderOptions{}));
  RETURN_IF_ERROR(
      CheckSceneSetup(options, renderer->scene(), renderer->ray_caster(), options.SurveyHeightM()));
  // One run per folder, and none while an orphaned COLMAP of a killed run
  // still writes its database (the lock is the first thing written).
  ASSIGN_OR_RETURN(const FolderLock lock, FolderLock::Acquire(work));
  RETURN_IF_ERROR(PrepareScanFolder(options, work));
  ASSIGN_OR_RETURN(const std::unique_ptr<ScanCoverage> coverage,
                   ScanCoverage::Build(options, renderer->scene(), renderer->ray_caster()));
  ScanSteps steps(options, work, *renderer, *coverage);
  RETURN_IF_ERROR(RunScanLoop(steps));
  if (options.baseline_qgc) RETURN_IF_ERROR(RunBaselines(steps));
  // The loop's own figures first: nothing after this can lose them.
  RETURN_IF_ERROR(WriteScanResult(steps.result(), work));
  if (options.compare_thesis && options.method != ScanMethod::kThesis) {
    RETURN_IF_ERROR(RunThesisComparison(steps));
    RETURN_IF_ERROR(WriteScanResult(steps.result(), work));
  }
  if (options.write_report) {
    RETURN_IF_ERROR(WriteScanReport(options, steps.result(), work, *renderer, *coverage));
  }
  return steps.result();
}

}  // namespace scanplan
