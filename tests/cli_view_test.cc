// `scanplan view` on a small scan work folder built here with the CLI (the
// block scene: a survey flown and "reconstructed" as its ground truth, then
// one iteration of views, a plan and its flight; no COLMAP, about 30 s), and
// the page it writes loaded by headless Chromium (viewer/capture.mjs: a local
// server, then file://): the number of objects in every layer must equal
// the work folder's, and the screenshot must not be blank.

#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "cli_runner.h"
#include "scanplan/io/mesh_io.h"
#include "scanplan/io/mission.h"
#include "scanplan/pipeline/scan_options.h"
#include "scanplan/viewpoints/view_plan.h"

namespace scanplan {
namespace {

namespace fs = std::filesystem;
using nlohmann::ordered_json;
using ::scanplan::testing::CliResult;
using ::scanplan::testing::ReadWholeFile;
using ::scanplan::testing::RunCli;
using ::testing::HasSubstr;

constexpr char kCamera[] = "PINHOLE,320,240,277.1,277.1,160,120";
constexpr char kRoi[] = "rect:-20,-20,20,20";

class CliViewTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new fs::path(fs::temp_directory_path() /
                        ("scanplan_cli_view_" + std::to_string(::getpid())));
    fs::remove_all(*dir_);
    const fs::path work = *dir_ / "work";
    fs::create_directories(work / "scene");
    const std::string w = work.string();
    const std::string scene = w + "/scene/block.obj";
    Run("scene --kind block --out " + scene);
    // The survey from a hover 3 m above home, flown and measured.
    Run(fmt::format(
        "survey --roi {} --altitude 28 --camera {} --home 0,0,3 --out {}/iter_00/mission.json",
        kRoi, kCamera, w));
    Run(
        fmt::format("fly --scene {} --mission {}/iter_00/mission.json --out {}/iter_00/flight "
                    "--name-prefix i00_",
                    scene, w, w));
    fs::copy(work / "iter_00" / "flight" / "sparse", work / "iter_00" / "poses");
    const CliResult eval = Run(fmt::format(
        "eval coverage --scene {} --cameras {}/iter_00/poses --gsd 0.06 --json", scene, w));
    std::ofstream(work / "iter_00" / "eval.json") << eval.out;
    // Its "reconstruction": the ground truth itself as the preview mesh.
    StatusOr<TriangleMesh> truth = ReadMesh(scene, MeshReadOptions{.skip_textures = true});
    ASSERT_TRUE(truth.ok()) << truth.status().ToString();
    fs::create_directories(work / "iter_00" / "recon");
    const Status written = WritePly(*truth, work / "iter_00" / "recon" / "preview_mesh.ply");
    ASSERT_TRUE(written.ok()) << written.ToString();
    // Iteration 1: views on that model, the flight through them, flown.
    Run(fmt::format(
        "views --mesh {}/iter_00/recon/preview_mesh.ply --gsd 0.06 --camera {} --roi {} "
        "--home 0,0,3 --out {}/iter_01/views.json",
        w, kCamera, kRoi, w));
    Run(
        fmt::format("plan --mesh {} --views {}/iter_01/views.json --roi rect:-30,-30,30,30 --out "
                    "{}/iter_01/mission.json",
                    scene, w, w));
    Run(
        fmt::format("fly --scene {} --mission {}/iter_01/mission.json --out {}/iter_01/flight "
                    "--name-prefix i01_",
                    scene, w, w));
    // scan.json as the loop writes it.
    ScanOptions scan;
    scan.scene = scene;
    scan.roi = Polygon2d::Rectangle(-20, -20, 20, 20);
    scan.camera = Camera{CameraModelId::kPinhole, 320, 240, {277.1, 277.1, 160, 120}};
    scan.target_gsd_m_per_px = 0.06;
    scan.coverage_spacing_m = 0.5;
    std::ofstream(work / "scan.json") << ScanOptionsToJson(scan).dump(2);
  }
  static void TearDownTestSuite() {
    if (std::getenv("KEEP")) return;
    fs::remove_all(*dir_);
    delete dir_;
  }
  static CliResult Run(const std::string& args) {
    CliResult result = RunCli(args);
    EXPECT_EQ(result.exit_code, 0) << "scanplan " << args << "\n" << result.err;
    return result;
  }
  static fs::path* dir_;
};

fs::path* CliViewTest::dir_ = nullptr;

ordered_json ReadDataJs(const fs::path& path) {
  std::string text = ReadWholeFile(path);
  const std::string prefix = "window.SCANPLAN_VIEW = ";
  EXPECT_EQ(text.rfind(prefix, 0), 0u);
  text = text.substr(prefix.size());
  while (!text.empty() && (text.back() == '\n' || text.back() == ';')) text.pop_back();
  return ordered_json::parse(text);
}

TEST_F(CliViewTest, PageShowsEveryLayerOfTheWorkFolder) {
  const fs::path work = *dir_ / "work";
  const fs::path page = *dir_ / "page";
  const CliResult view = RunCli("view " + work.string() + " --out " + page.string());
  ASSERT_EQ(view.exit_code, 0) << view.err;
  EXPECT_THAT(view.out, HasSubstr("open " + (page / "index.html").string()));
  for (const char* file : {"index.html", "viewer.js", "data.js"}) {
    EXPECT_TRUE(fs::exists(page / file)) << file;
  }

  // What the work folder holds.
  const StatusOr<Mission> survey = ReadMission(work / "iter_00" / "mission.json");
  const StatusOr<Mission> mission = ReadMission(work / "iter_01" / "mission.json");
  const StatusOr<ViewPlan> plan = ReadViewPlan(work / "iter_01" / "views.json");
  ASSERT_TRUE(survey.ok() && mission.ok() && plan.ok());
  const size_t views = plan->views.size();
  ASSERT_GT(views, 5u);
  const size_t clusters = plan->report.at("clusters").size();

  // data.js says the same.
  const ordered_json data = ReadDataJs(page / "data.js");
  ASSERT_EQ(data["iterations"].size(), 2u);
  const ordered_json& it1 = data["iterations"][1];
  EXPECT_EQ(it1["views"].size(), views);
  EXPECT_EQ(it1["clusters"].size(), clusters);
  EXPECT_EQ(it1["flights"].size(), mission->flights.size());
  EXPECT_EQ(data["iterations"][0]["flights"].size(), survey->flights.size());
  size_t photos = 0, flown = 0;
  for (const ordered_json& v : it1["views"]) {
    flown += v["flown"].get<bool>();
    if (!v["photo"].is_null()) {
      ++photos;
      EXPECT_TRUE(fs::exists(page / v["photo"].get<std::string>())) << v["photo"];
    }
  }
  EXPECT_EQ(flown, mission->NumCaptures());
  EXPECT_EQ(photos, mission->NumCaptures());
  ASSERT_EQ(data["meshes"].size(), 2u);  // the truth, the survey's preview
  EXPECT_EQ(data["meshes"][0]["id"], "truth");
  EXPECT_EQ(data["meshes"][1]["id"], "preview00");
  ASSERT_FALSE(it1["deficient"].is_null());
  EXPECT_GT(it1["deficient"]["num_triangles"].get<int>(), 0);

  // Headless Chromium draws them: counts read from the page.
  const fs::path capture =
      fs::path(SCANPLAN_TEST_DATA_DIR).parent_path().parent_path() / "viewer" / "capture.mjs";
  const CliResult captured = ::scanplan::testing::RunShell(
      "node " + capture.string() + " " + page.string() + " " + (*dir_ / "capture").string());
  ASSERT_EQ(captured.exit_code, 0) << captured.out;
  const std::string& out = captured.out;
  // capture.mjs prints one JSON line (the last line starting with '{').
  std::string line;
  for (size_t start = 0; start < out.size();) {
    const size_t end = std::min(out.find('\n', start), out.size());
    if (out[start] == '{') line = out.substr(start, end - start);
    start = end + 1;
  }
  const ordered_json result = ordered_json::parse(line);
  const ordered_json& counts = result["counts"];
  EXPECT_EQ(counts["mesh:truth"], data["meshes"][0]["num_triangles"]) << counts.dump();
  EXPECT_EQ(counts["mesh:preview00"], data["meshes"][1]["num_triangles"]);
  EXPECT_EQ(counts["iter1:views"], views);
  EXPECT_EQ(counts["iter1:clusters"], clusters);
  EXPECT_EQ(counts["iter1:flights"], mission->flights.size());
  EXPECT_EQ(counts["iter0:flights"], survey->flights.size());
  EXPECT_EQ(counts["iter1:deficient"], it1["deficient"]["num_triangles"]);
  size_t points = 0;
  for (const Flight& f : mission->flights) points += f.waypoints.size() + 2;  // home ... home
  EXPECT_EQ(counts["iter1:flight_points"], points);
  EXPECT_EQ(counts["home"], 1);
  EXPECT_EQ(counts["roi"], 1);
  EXPECT_TRUE(result["nonblank"].get<bool>()) << result.dump();
  EXPECT_GT(result["distinct_colors"].get<int>(), 8);
  // And from the folder, without a server.
  EXPECT_EQ(result["file_counts"], counts);
}

// Needs no work folder of its own (the suite's takes half a minute).
class CliViewInputTest : public ::scanplan::testing::CliTest {};

TEST_F(CliViewInputTest, NotAWorkFolderExitsOne) {
  const CliResult result =
      RunCli("view " + (dir_ / "nowhere").string() + " --out " + (dir_ / "page").string());
  EXPECT_EQ(result.exit_code, 1);
  EXPECT_THAT(result.err, HasSubstr((dir_ / "nowhere" / "scan.json").string()));
}

}  // namespace
}  // namespace scanplan
