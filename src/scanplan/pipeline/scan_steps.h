#pragma once

// The scan loop's step executor: the steps of one iteration (survey, views,
// plan, fly, evaluate, recon, report) over a work folder it owns
// (pipeline/scan_loop.h has the folder's map). Each step writes its output
// once, atomically, and skips itself when the output exists, so a killed
// run resumes from its last completed step; outputs are read back only
// then. The drivers (scan_loop.h, scan_compare.h) call the steps in order.

#include <Eigen/Core>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "scanplan/eval/coverage.h"
#include "scanplan/flight/flight_zone.h"
#include "scanplan/geometry/mesh.h"
#include "scanplan/geometry/raycaster.h"
#include "scanplan/io/colmap_model.h"
#include "scanplan/io/mission.h"
#include "scanplan/mission/view_mission.h"
#include "scanplan/pipeline/planning_space.h"
#include "scanplan/pipeline/scan_coverage.h"
#include "scanplan/pipeline/scan_options.h"
#include "scanplan/recon/ray_free_space.h"
#include "scanplan/sim/renderer.h"
#include "scanplan/util/status.h"
#include "scanplan/util/timer.h"
#include "scanplan/viewpoints/view_plan.h"

namespace scanplan {

struct ScanStepTime {
  int iteration = 0;     // -1: the QGroundControl-like baseline
  std::string step;      // survey, views, predict, plan, fly, eval, recon
  double seconds = 0.0;  // as measured when the step ran (times.json)
  bool resumed = false;  // done by an earlier run
};

// One iteration's figures (iter_NN/report.json).
struct ScanIteration {
  int iteration = 0;
  int new_photos = 0;     // this iteration's flight
  int total_photos = 0;   // every photo so far
  int flights = 0;        // batteries of this iteration's mission
  double length_m = 0.0;  // this iteration's path, home to home
  double time_s = 0.0;    // its estimated time (mission/mission_time.h)
  // Least distance of this iteration's path from the ground truth, m.
  double min_clearance_m = 0.0;
  // Coverage of the ground truth by every photo so far (eval/coverage.h).
  double covered_of_coverable = 0.0;
  double single_view_of_coverable = 0.0;
  double seen_of_coverable = 0.0;
  double covered_area_m2 = 0.0;
  double coverable_area_m2 = 0.0;
  // The reconstruction of every photo so far against the ground truth:
  // sparse points' accuracy, preview mesh's completeness at 5 and 10 cm.
  // Not reconstructed (a baseline with ScanOptions::baseline_recon off):
  // "model" is null in report.json and these are 0.
  bool reconstructed = true;
  int64_t points = 0;
  double accuracy_mean_m = 0.0;
  double accuracy_median_m = 0.0;
  double completeness_5cm = 0.0;
  double completeness_10cm = 0.0;
  // The coverage its views expected of the preview (views.json's
  // "predicted"), beside covered_of_coverable; NaN for the survey, a
  // baseline or a plan without views.
  double predicted_covered_of_coverable = 0.0;
  // Targets of its views no candidate could see (views.json's
  // "unseen_targets"), and their area, m^2; 0 when none or not planned.
  int unseen_targets = 0;
  double unseen_area_m2 = 0.0;
  // Capture efficiency (DESIGN.md): E = the photos after the survey x the
  // footprint at the target GSD / (2 x covered area) (NaN for the survey);
  // the same with the survey's photos; flight minutes of every flight so
  // far, survey included, per 100 m^2 covered; COLMAP's seconds per new
  // photo (NaN when not reconstructed). NaN also when nothing is covered.
  double efficiency = 0.0;
  double efficiency_with_survey = 0.0;
  double flight_min_per_100m2 = 0.0;
  double colmap_s_per_photo = 0.0;
  nlohmann::ordered_json json;  // the whole file
};

struct ScanResult {
  int iterations = 0;  // after the survey
  int photos = 0;
  std::vector<ScanStepTime> times;
  std::vector<ScanIteration> per_iteration;  // 0 = the survey
  StopReason stopped = StopReason::kMaxIterations;
  // The QGroundControl-like capture (iteration -1), when flown.
  std::optional<ScanIteration> baseline_qgc;
  Status baseline_error;  // why the baseline failed, when it did
  // The same capture planned for 1, 2, 3 and 4 times the rings' budget,
  // measured on its planned poses only (baseline_qgc/sweep.json): how many
  // photos a QGroundControl user needs for the loop's coverage.
  struct BaselinePoint {
    int photos = 0;  // survey + rings
    double covered_of_coverable = 0.0;
    double min_clearance_m = 0.0;  // rings' least distance from the ground truth
  };
  std::vector<BaselinePoint> baseline_qgc_sweep;
  // The strong baseline (baseline_pro/sweep.json; pipeline/scan_compare.h).
  struct ProPoint {
    double density = 1.0;  // overlaps' gaps divided by this; ring photos times it
    int photos = 0;
    int flights = 0;
    double time_s = 0.0;  // the flight-time estimate of all its flights
    double covered_of_coverable = 0.0;
    double min_clearance_m = 0.0;  // least distance of its flights from the ground truth
  };
  std::vector<ProPoint> baseline_pro_sweep;
  Status baseline_pro_error;  // why it failed, when it did
  // The thesis method's loop from the same survey, when compared.
  struct Comparison {
    int iterations = 0;
    StopReason stopped = StopReason::kMaxIterations;
    std::vector<ScanIteration> per_iteration;
  };
  std::optional<Comparison> thesis;
  Status thesis_error;  // why the thesis method's loop failed, when it did
};

// The folder of iteration `iteration` in a work folder: iter_NN.
std::filesystem::path ScanIterationDir(const std::filesystem::path& work_dir, int iteration);

// Reads a JSON file a step wrote (DATA_LOSS naming it when not JSON).
StatusOr<nlohmann::ordered_json> ReadStepJson(const std::filesystem::path& path,
                                              std::string_view what);
// Whether `flight_dir` holds a finished flight of `mission`: its report and
// a readable model of true poses with one image per capture.
bool FlightDone(const std::filesystem::path& flight_dir, const Mission& mission);
// Copies a flight's photos into `photos_dir` (skipping those already there).
Status CollectPhotos(const std::filesystem::path& flight_dir, const ColmapModel& flight_poses,
                     const std::filesystem::path& photos_dir);
// Appends `flight`'s images (with their cameras) to `all`, renumbered.
Status AppendPoses(const ColmapModel& flight, ColmapModel& all);

class ScanSteps {
 public:
  // `renderer` renders options.scene and `coverage` measures it; both must
  // outlive the executor. The folder must exist (scan_loop.h prepares it).
  ScanSteps(const ScanOptions& options, std::filesystem::path work, const Renderer& renderer,
            const ScanCoverage& coverage);

  const ScanOptions& options() const { return options_; }
  const std::filesystem::path& work() const { return work_; }
  std::filesystem::path Dir(int it) const { return ScanIterationDir(work_, it); }
  const Renderer& renderer() const { return renderer_; }
  const ScanCoverage& coverage() const { return coverage_; }
  // The run's figures so far; the drivers fill the parts that are theirs.
  ScanResult& result() { return result_; }
  // Every photo the loop's flights took so far (Fly appends).
  const ColmapModel& all_poses() const { return all_poses_; }

  // iter_00/mission.json.
  Status Survey();
  // iter_NN/views.json and its "predicted" coverage; false when view
  // planning found nothing to photograph.
  StatusOr<bool> Views(int it);
  // iter_NN/mission.json through the views.
  Status Plan(int it);
  // iter_NN/flight/ (refused when it violates the clearance), its photos
  // into photos/ and all_poses().
  Status Fly(int it);
  // dir/eval.json: coverage of the ground truth by `poses`.
  Status Evaluate(int it, const std::filesystem::path& dir, const ColmapModel& poses);
  // dir/recon/ from `photos` and COLMAP's `database`.
  Status Recon(int it, const std::filesystem::path& dir, const ColmapModel& poses,
               const std::filesystem::path& photos, const std::filesystem::path& database);
  // dir/report.json. `reconstructed`: whether dir/recon holds the photos'
  // model (its figures in the report; without it "model" is null). A
  // report written without the model is written again once there is one.
  StatusOr<ScanIteration> Report(int it, const std::filesystem::path& dir, const ColmapModel& poses,
                                 int new_photos, bool reconstructed = true);
  // Records a step's time (its earlier one when resumed) in times.json and
  // the result, and calls options.after_step when it ran.
  Status Step(int it, const char* name, bool resumed);
  // Restarts the clock of the next step.
  void StartStep() { timer_.Restart(); }

 private:
  // The planning space of iteration `it` (on iteration it - 1's model),
  // built once and kept for its views and its flight.
  StatusOr<const PlanningSpace*> PlanningFor(int it);
  // Notes the seconds of a step's stages for times.json ("NN/step/stage";
  // written with the step's own time): the planning space's setup first.
  Status RecordStages(int it, const char* step, double setup_s,
                      const std::vector<std::pair<std::string, double>>& stages);
  Status LoadTimes();

  const ScanOptions& options_;
  const std::filesystem::path work_;
  const Renderer& renderer_;
  const ScanCoverage& coverage_;
  const bool thesis_;
  // The drone takes off from home and climbs to a hover above it: plans and
  // flights start there.
  const Eigen::Vector3d hover_;
  const double survey_height_m_;  // ENU z of the survey's flight lines
  std::unique_ptr<PlanningSpace> planning_;
  int planning_iteration_ = -1;
  // The last iteration's views, as Views left them (Plan's input).
  std::pair<int, ViewPlan> views_{-1, ViewPlan{}};
  ScanResult result_;
  nlohmann::ordered_json step_times_;  // times.json: "NN/step" -> seconds
  ColmapModel all_poses_;
  Timer timer_;
};

}  // namespace scanplan
