// The scan loop end to end on the bundled block scene, small enough for CI
// (320 x 240 photos, 512 features, a 6 cm target GSD, one iteration after
// the survey), in three tests that CTest runs as a fixture
// (tests/CMakeLists.txt): the uninterrupted run (the loop's figures, its
// report, every flight keeping the clearance) writes a work folder that the
// other two, run in parallel after it, copy: a run killed after each step
// and resumed giving the same files, and the QGroundControl-like baseline
// over the finished folder. The folder stays in the build tree
// (SCANPLAN_BINARY_DIR/scan_loop_e2e; a part that passed removes its own
// copies), so each part also runs alone with `ctest -R` (CTest runs the
// uninterrupted one first).

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "scanplan/io/obj_writer.h"
#include "scanplan/pipeline/scan_loop.h"
#include "scanplan/pipeline/scan_view.h"
#include "scanplan/sim/scenes.h"
#include "scanplan/util/file_util.h"

namespace scanplan {
namespace {

namespace fs = std::filesystem;

std::string Slurp(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

class ScanLoopE2eTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    scene_ = new StatusOr<Scene>(BuildScene(SceneKind::kBlock, SceneOptions{.seed = 1}));
    ASSERT_TRUE(scene_->ok()) << scene_->status().ToString();
    options_ = new ScanOptions;
    options_->scene = Dir() / "block.obj";
    options_->roi.vertices = (*scene_)->info.roi_polygon_xy;
    options_->home = (*scene_)->info.home;
    options_->camera = Camera{CameraModelId::kPinhole, 320, 240, {277.1, 277.1, 160, 120}};
    options_->survey.altitude_m = 28.0;
    options_->survey.front_overlap = 0.75;
    options_->survey.side_overlap = 0.6;
    options_->survey.margin_footprints = 0.25;
    options_->survey.oblique = false;  // the nadir lawn-mower: 4-5 times fewer photos
    options_->target_gsd_m_per_px = 0.06;
    options_->max_iterations = 1;
    options_->recon.max_num_features = 512;
    // 320 x 240 photos with 512 features give few lines of sight: the
    // default 1 m margin (erosion 2) leaves a survey's free space too thin
    // for more than 14 views here, so this test keeps RayFreeSpace's own 1.
    // Every flight is still checked against the ground truth.
    options_->free_space.erosion_cells = 1;
  }
  static void TearDownTestSuite() {
    delete scene_;
    delete options_;
  }

  // One folder per build (a Release and a sanitizer build may run at once):
  // the scene, the uninterrupted run's "whole", and one folder per part.
  static fs::path Dir() { return fs::path(SCANPLAN_BINARY_DIR) / "scan_loop_e2e"; }

  // A copy of the uninterrupted run's folder for a part to run on, at `name`
  // (replaced); fails when the uninterrupted part has not run.
  static fs::path CopyOfWhole(const std::string& name) {
    const fs::path copy = Dir() / name;
    fs::remove_all(copy);
    if (!fs::exists(Dir() / "whole" / "report.json")) {
      ADD_FAILURE() << Dir() / "whole"
                    << " holds no finished scan: run "
                    << "ScanLoopE2eTest.UninterruptedRunImprovesCoverageSafely first (CTest does)";
      return copy;
    }
    fs::copy(Dir() / "whole", copy, fs::copy_options::recursive);
    return copy;
  }

  static StatusOr<Scene>* scene_;
  static ScanOptions* options_;
};
StatusOr<Scene>* ScanLoopE2eTest::scene_ = nullptr;
ScanOptions* ScanLoopE2eTest::options_ = nullptr;

TEST_F(ScanLoopE2eTest, UninterruptedRunImprovesCoverageSafely) {
  fs::remove_all(Dir());
  fs::create_directories(Dir());
  ASSERT_TRUE(WriteObj((*scene_)->mesh, options_->scene, ObjWriteOptions{}).ok());
  const fs::path whole = Dir() / "whole";
  StatusOr<ScanResult> result = RunScan(*options_, whole);
  ASSERT_TRUE(result.ok()) << result.status().ToString();
  ASSERT_EQ(result->per_iteration.size(), 2u);
  const ScanIteration& survey = result->per_iteration[0];
  const ScanIteration& first = result->per_iteration[1];
  // The survey at 28 m sees the ground at 10 cm/px, coarser than the 6 cm
  // target's 9 cm tolerance: only roofs (nearer the camera) can count. The
  // planned views must add most of the rest.
  EXPECT_LT(survey.covered_of_coverable, 0.5);
  EXPECT_GT(first.covered_of_coverable, survey.covered_of_coverable + 0.3);
  EXPECT_GT(first.new_photos, 0);
  EXPECT_EQ(first.total_photos, survey.total_photos + first.new_photos);
  EXPECT_EQ(result->photos, first.total_photos);
  // The reports carry the simulator's check: the drone radius plus margin
  // (1 m) required, and each flight's closest approach to the truth (a
  // violation would have failed the run).
  for (const ScanIteration& it : result->per_iteration) {
    EXPECT_EQ(it.json.at("flight").at("required_clearance_m"), 1.0);
    EXPECT_GE(it.min_clearance_m, 1.0) << "iteration " << it.iteration;
    EXPECT_LT(it.min_clearance_m, 40.0) << "a real distance, not a placeholder";
    EXPECT_GT(it.points, 0);
  }
  for (const char* file :
       {"report.json", "report.md", "times.json", "figures/coverage_survey.png",
        "figures/coverage_final_se.png", "figures/flights_top.png",
        "figures/coverage_vs_iteration.png", "iter_01/views.json", "iter_01/report.json"}) {
    EXPECT_TRUE(fs::exists(whole / file)) << file;
  }
  const nlohmann::json report = nlohmann::json::parse(Slurp(whole / "report.json"));
  EXPECT_EQ(report.at("per_iteration").size(), 2u);
  EXPECT_EQ(report.at("stopped"), StopReasonName(result->stopped));
  // The coverage split by the ground truth's materials adds up to the whole.
  const nlohmann::json eval = nlohmann::json::parse(Slurp(whole / "iter_01" / "eval.json"));
  ASSERT_GE(eval.at("materials").size(), 2u);
  int64_t covered = 0;
  int64_t coverable = 0;
  for (const nlohmann::json& row : eval.at("materials")) {
    covered += row.at("covered_samples").get<int64_t>();
    coverable += row.at("coverable_samples").get<int64_t>();
  }
  EXPECT_EQ(covered, eval.at("covered_samples").get<int64_t>());
  EXPECT_EQ(coverable, eval.at("coverable_samples").get<int64_t>());
  const std::string report_md = Slurp(whole / "report.md");
  EXPECT_NE(report_md.find("## What was missed, by material"), std::string::npos);
  EXPECT_EQ(report_md.find("## Against other captures"), std::string::npos) << "none flown";
  EXPECT_NE(report_md.find("Survey: a nadir lawn-mower at 28 m."), std::string::npos);
  EXPECT_NE(report_md.find("views up to 40 degrees from a target's normal, 55 for a target with "
                           "fewer than two flyable views there."),
            std::string::npos);

  // The viewer shows the loop's figure: the same function, the same
  // options, the reachable test included.
  const StatusOr<ScanViewSummary> page = WriteScanView(whole, Dir() / "page", ScanViewOptions{});
  ASSERT_TRUE(page.ok()) << page.status().ToString();
  EXPECT_EQ(page->covered_of_coverable, first.covered_of_coverable);
}

TEST_F(ScanLoopE2eTest, AKilledRunResumesToTheSameFiles) {
  // The uninterrupted run's figures, read back by a run over a copy of its
  // finished folder, which does nothing again.
  const fs::path whole = CopyOfWhole("finished");
  ASSERT_FALSE(::testing::Test::HasFailure());
  StatusOr<ScanResult> result = RunScan(*options_, whole);
  ASSERT_TRUE(result.ok()) << result.status().ToString();
  for (const ScanStepTime& t : result->times) EXPECT_TRUE(t.resumed) << t.iteration << t.step;
  ASSERT_EQ(result->per_iteration.size(), 2u);
  const ScanIteration& first = result->per_iteration[1];

  // A kill after the survey's reconstruction, then after each step of
  // iteration 1 in turn: the work folder as the killed process left it
  // (the uninterrupted run's files up to that step, a half-written file of
  // the next), run on until the hook kills it again. COLMAP is not
  // bit-reproducible from run to run (point counts differ by a few), so the
  // kills come before the reconstruction the next steps read, and the files
  // compared are those computed from the same inputs.
  const fs::path killed = CopyOfWhole("killed");
  ASSERT_FALSE(::testing::Test::HasFailure());
  for (const char* gone : {"iter_01/views.json", "iter_01/mission.json", "iter_01/flight",
                           "iter_01/poses", "iter_01/recon", "iter_01/eval.json",
                           "iter_01/report.json", "report.json", "report.md", "figures"}) {
    fs::remove_all(killed / gone);
  }
  for (const auto& entry : fs::directory_iterator(killed / "photos")) {
    if (entry.path().filename().string().rfind("i01_", 0) == 0) fs::remove(entry.path());
  }
  // What a kill mid-write leaves: the atomic writer's temporary file (never
  // read), and a flight folder whose report exists but whose poses were not
  // all written (flown again).
  std::ofstream(killed / "iter_01" / "mission.tmp-99999.json") << "{\"format\": \"scanpl";
  fs::create_directories(killed / "iter_01" / "flight" / "sparse");
  fs::copy_file(whole / "iter_01" / "flight" / "flight_report.json",
                killed / "iter_01" / "flight" / "flight_report.json");
  fs::copy_file(whole / "iter_01" / "flight" / "sparse" / "cameras.txt",
                killed / "iter_01" / "flight" / "sparse" / "cameras.txt");
  for (const std::string step : {"views", "predict", "plan", "fly", "eval"}) {
    ScanOptions kill = *options_;
    kill.after_step = [step](int iteration, std::string_view done) {
      return iteration == 1 && done == step ? CancelledError("killed") : OkStatus();
    };
    StatusOr<ScanResult> stopped = RunScan(kill, killed);
    EXPECT_EQ(stopped.status().code(), StatusCode::kCancelled) << step;
    if (step == "plan") {
      EXPECT_FALSE(fs::exists(killed / "iter_01" / "flight" / "sparse" / "images.txt"));
      EXPECT_EQ(Slurp(killed / "iter_01" / "mission.json"),
                Slurp(whole / "iter_01" / "mission.json"));
    }
  }
  StatusOr<ScanResult> resumed = RunScan(*options_, killed);
  ASSERT_TRUE(resumed.ok()) << resumed.status().ToString();
  int resumed_steps = 0;
  for (const ScanStepTime& t : resumed->times) {
    resumed_steps += t.resumed;
    if (t.iteration == 0 || t.step != "recon") {
      EXPECT_TRUE(t.resumed) << t.iteration << " " << t.step;
      EXPECT_GT(t.seconds, 0.0) << "the first run's time is kept: " << t.step;
    }
  }
  // survey, fly, eval, recon of 0; views, predict, plan, fly, eval of 1
  EXPECT_EQ(resumed_steps, 9);
  for (const char* file : {"iter_01/views.json", "iter_01/mission.json",
                           "iter_01/flight/sparse/images.txt", "iter_01/eval.json"}) {
    EXPECT_EQ(Slurp(killed / file), Slurp(whole / file)) << file;
  }
  EXPECT_EQ(resumed->photos, result->photos);
  ASSERT_EQ(resumed->per_iteration.size(), 2u);
  EXPECT_NEAR(resumed->per_iteration[1].covered_of_coverable, first.covered_of_coverable, 1e-12);
  if (!HasFailure()) {  // a failed part keeps its folders to look at
    fs::remove_all(whole);
    fs::remove_all(killed);
  }
}

TEST_F(ScanLoopE2eTest, TheQGroundControlLikeBaselineOverTheFinishedFolder) {
  const fs::path whole = CopyOfWhole("qgc");
  ASSERT_FALSE(::testing::Test::HasFailure());
  // The QGroundControl-like baseline over the finished folder, first flown
  // and measured without COLMAP (--no-baseline-recon).
  ScanOptions baseline = *options_;
  baseline.baseline_qgc = true;
  baseline.baseline_recon = false;
  StatusOr<ScanResult> flown = RunScan(baseline, whole);
  ASSERT_TRUE(flown.ok()) << flown.status().ToString();
  ASSERT_TRUE(flown->baseline_qgc.has_value()) << flown->baseline_error.ToString();
  ASSERT_EQ(flown->per_iteration.size(), 2u);
  const ScanIteration& survey = flown->per_iteration[0];
  const ScanIteration& first = flown->per_iteration[1];
  const ScanIteration qgc = *flown->baseline_qgc;
  EXPECT_FALSE(qgc.reconstructed);
  EXPECT_FALSE(fs::exists(whole / "baseline_qgc" / "recon"));
  EXPECT_TRUE(
      nlohmann::json::parse(Slurp(whole / "baseline_qgc" / "report.json")).at("model").is_null());
  // The survey's photos plus rings of at most as many as the loop took
  // after it; the survey's covered surface stays covered.
  EXPECT_GT(qgc.new_photos, 0);
  EXPECT_LE(qgc.new_photos, first.new_photos);
  EXPECT_EQ(qgc.total_photos, survey.total_photos + qgc.new_photos);
  EXPECT_GE(qgc.covered_area_m2, survey.covered_area_m2);
  EXPECT_GE(qgc.min_clearance_m, 1.0) << "the baseline is flown with the same 1 m clearance";
  EXPECT_THAT(Slurp(whole / "report.md"),
              ::testing::AllOf(::testing::HasSubstr("| QGroundControl-like |"),
                               ::testing::HasSubstr("| not reconstructed | – | – |"),
                               ::testing::HasSubstr("QGroundControl-like: the same survey"),
                               ::testing::Not(::testing::HasSubstr("Thesis method:"))));
  // Then asked for its reconstruction: the next run makes it, and the
  // figures gain the model without the flight or coverage changing.
  baseline.baseline_recon = true;
  StatusOr<ScanResult> rebuilt = RunScan(baseline, whole);
  ASSERT_TRUE(rebuilt.ok()) << rebuilt.status().ToString();
  ASSERT_TRUE(rebuilt->baseline_qgc.has_value()) << rebuilt->baseline_error.ToString();
  EXPECT_TRUE(rebuilt->baseline_qgc->reconstructed);
  EXPECT_GT(rebuilt->baseline_qgc->points, 0);
  EXPECT_EQ(rebuilt->baseline_qgc->total_photos, qgc.total_photos);
  EXPECT_EQ(rebuilt->baseline_qgc->covered_of_coverable, qgc.covered_of_coverable);
  EXPECT_THAT(Slurp(whole / "report.md"),
              ::testing::Not(::testing::HasSubstr("not reconstructed")));
  if (!HasFailure()) fs::remove_all(whole);
}

}  // namespace
}  // namespace scanplan
