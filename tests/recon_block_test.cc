// `scanplan recon` on simulated photos (issue 4's acceptance test): the block
// scene, a 40-photo survey at 640 x 480 rendered by `scanplan fly`, then
// COLMAP in both modes. Known poses: every photo registered and the points on
// the true surface. SfM on the same database (nothing extracted or matched
// again), georeferenced onto the true camera centres: every photo
// registered, centres within a fraction of the GSD. Incremental: photos
// added to a database match only the new pairs.
// Slow (COLMAP, about 3 minutes on 2 cores); CTest label "slow".

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "cli_runner.h"
#include "scanplan/io/colmap_model.h"
#include "scanplan/io/image_io.h"
#include "scanplan/io/mesh_io.h"
#include "scanplan/recon/free_space.h"

namespace scanplan {
namespace {

namespace fs = std::filesystem;
using ::scanplan::testing::CliResult;
using ::scanplan::testing::ReadWholeFile;
using ::scanplan::testing::RunCli;
using ::testing::HasSubstr;

// The survey's photos are 640 x 480 with f = 500 px at about 28 m above the
// ground (block roofs up to ~12 m): GSD about 28 / 500 = 5.6 cm per pixel.
constexpr double kGsdM = 0.056;

class ReconBlockTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = fs::temp_directory_path() / ("scanplan_recon_block_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    const std::string d = dir_.string();
    ASSERT_EQ(RunCli("scene --kind block --seed 1 --out " + d + "/block.obj").exit_code, 0);
    ASSERT_EQ(
        RunCli("survey --roi rect:-15,-13,14,13 --altitude 28 --camera sim640 "
               "--front-overlap 0.8 --side-overlap 0.6 --margin 0.25 --home -18,-18,2 --out " +
               d + "/survey.json")
            .exit_code,
        0);
    const CliResult fly = RunCli("fly --scene " + d + "/block.obj --mission " + d +
                                 "/survey.json --out " + d + "/flight");
    ASSERT_EQ(fly.exit_code, 0) << fly.err;
  }
  static void TearDownTestSuite() { fs::remove_all(dir_); }

  static nlohmann::json Report(const fs::path& out) {
    return nlohmann::json::parse(ReadWholeFile(out / "report.json"));
  }

  static fs::path dir_;
};
fs::path ReconBlockTest::dir_;

TEST_F(ReconBlockTest, KnownPosesThenSfmOnTheSameDatabase) {
  const std::string d = dir_.string();
  const CliResult known =
      RunCli("recon --images " + d + "/flight/images --poses " + d +
             "/flight/sparse --truth-mesh " + d + "/block.obj --out " + d + "/known");
  ASSERT_EQ(known.exit_code, 0) << known.err;
  EXPECT_THAT(known.out, HasSubstr("40 of 40 photos registered"));
  const nlohmann::json report = Report(dir_ / "known");
  std::printf("known poses: %s\n", report.dump().c_str());
  EXPECT_EQ(report["images"]["registered"], 40);
  EXPECT_GT(report["points"]["count"].get<int>(), 2000);
  EXPECT_LT(report["points"]["mean_reprojection_error_px"].get<double>(), 1.0);
  // The poses are the truth, so the points lie on the true surface.
  EXPECT_LT(report["points_to_truth_m"]["median"].get<double>(), 0.5 * kGsdM);
  EXPECT_LT(report["points_to_truth_m"]["p90"].get<double>(), 2 * kGsdM);
  // The preview mesh is coarse (sparse points, no smoothing) but on the surface.
  // Measured: median 1.4 cm, p90 0.27 m (large triangles span the walls a
  // nadir survey barely sees; they are what the next step looks for).
  EXPECT_LT(report["mesh_to_truth_m"]["median"].get<double>(), 0.1);
  EXPECT_LT(report["mesh_to_truth_m"]["p90"].get<double>(), 0.6);
  EXPECT_GT(report["preview_mesh"]["triangles"].get<int>(), 1000);
  EXPECT_LT(report["pairs"]["selected"].get<int>(), 780);  // geometry-chosen, not all 780

  // The preview mesh and the free space read back; the air above the block's
  // centre is known free, the ground below it is not.
  const auto mesh = ReadMesh(dir_ / "known" / "preview_mesh.ply");
  ASSERT_TRUE(mesh.ok()) << mesh.status().message();
  EXPECT_EQ(static_cast<int>(mesh->triangles.size()), report["preview_mesh"]["triangles"]);
  const auto free_space = ReadFreeSpace(dir_ / "known" / "free_space.ply");
  ASSERT_TRUE(free_space.ok()) << free_space.status().message();
  EXPECT_GT(free_space->FreeVolumeM3(), 1000.0);
  EXPECT_TRUE(free_space->IsKnownFree(Eigen::Vector3d(0, 0, 20)));
  EXPECT_FALSE(free_space->IsKnownFree(Eigen::Vector3d(0, 0, -3)));

  const CliResult sfm = RunCli(
      "recon --sfm --images " + d + "/flight/images --poses " + d + "/flight/sparse --database " +
      d + "/known/database.db --truth-mesh " + d + "/block.obj --out " + d + "/sfm");
  ASSERT_EQ(sfm.exit_code, 0) << sfm.err;
  const nlohmann::json sfm_report = Report(dir_ / "sfm");
  std::printf("sfm: %s\n", sfm_report.dump().c_str());
  EXPECT_EQ(sfm_report["images"]["new"], 0);
  EXPECT_EQ(sfm_report["pairs"]["matched_now"], 0);
  EXPECT_EQ(sfm_report["images"]["registered"], 40);
  EXPECT_LT(sfm_report["camera_center_error_m"]["median"].get<double>(), 0.25 * kGsdM);
  EXPECT_LT(sfm_report["camera_center_error_m"]["max"].get<double>(), kGsdM);
  EXPECT_LT(sfm_report["camera_rotation_error_deg"]["max"].get<double>(), 0.2);
  EXPECT_EQ(sfm_report["alignment"]["inliers"], 40);
  EXPECT_LT(sfm_report["points_to_truth_m"]["median"].get<double>(), 0.5 * kGsdM);
  EXPECT_LT(sfm_report["mesh_to_truth_m"]["median"].get<double>(), 0.1);
  // COLMAP's own model_aligner lands within millimetres of ours.
  EXPECT_LT(sfm_report["model_aligner_difference_m"]["max"].get<double>(), 0.01);
  const auto model = ReadColmapModel(dir_ / "sfm" / "sparse");
  ASSERT_TRUE(model.ok()) << model.status().message();
  EXPECT_EQ(model->images.size(), 40u);
}

TEST_F(ReconBlockTest, AddedPhotosMatchOnlyNewPairs) {
  const std::string d = dir_.string();
  // The first 20 photos alone, then all 40 into the same database.
  fs::create_directories(dir_ / "first" / "images");
  std::vector<fs::path> photos;
  for (const auto& entry : fs::directory_iterator(dir_ / "flight" / "images")) {
    photos.push_back(entry.path());
  }
  std::sort(photos.begin(), photos.end());
  ASSERT_EQ(photos.size(), 40u);
  for (int i = 0; i < 20; ++i) {
    fs::copy_file(photos[i], dir_ / "first" / "images" / photos[i].filename());
  }
  const CliResult first = RunCli("recon --images " + d + "/first/images --poses " + d +
                                 "/flight/sparse --out " + d + "/first/out");
  ASSERT_EQ(first.exit_code, 0) << first.err;
  const nlohmann::json r1 = Report(dir_ / "first" / "out");
  EXPECT_EQ(r1["images"]["new"], 20);
  EXPECT_EQ(r1["images"]["registered"], 20);

  const CliResult second = RunCli("recon --images " + d + "/flight/images --poses " + d +
                                  "/flight/sparse --matching pairs --database " + d +
                                  "/first/out/database.db --out " + d + "/second");
  ASSERT_EQ(second.exit_code, 0) << second.err;
  const nlohmann::json r2 = Report(dir_ / "second");
  std::printf("incremental: %s\n", r2.dump().c_str());
  EXPECT_EQ(r2["images"]["new"], 20);
  EXPECT_EQ(r2["images"]["registered"], 40);
  // The first run matched all 190 pairs of its 20 photos (exhaustive for
  // small sets), so every pair matched now involves a new photo.
  EXPECT_EQ(r1["pairs"]["matched_now"], 190);
  std::set<std::string> old_photos;
  for (int i = 0; i < 20; ++i) old_photos.insert(photos[i].filename().string());
  // The pose-guided matcher writes COLMAP's raw matches file: per pair a
  // "name1 name2" line, its "i j" match lines, then an empty line.
  EXPECT_EQ(r2["matcher"], "guided");
  std::istringstream pairs(ReadWholeFile(dir_ / "second" / "work" / "matches.txt"));
  int lines = 0;
  bool header = true;
  for (std::string line; std::getline(pairs, line);) {
    if (line.empty()) {
      header = true;
      continue;
    }
    if (!header) continue;
    header = false;
    ++lines;
    std::istringstream names(line);
    std::string a, b;
    names >> a >> b;
    EXPECT_FALSE(old_photos.count(a) != 0 && old_photos.count(b) != 0) << a << " " << b;
  }
  EXPECT_EQ(lines, r2["pairs"]["matched_now"].get<int>());
  EXPECT_GT(lines, 0);
  EXPECT_LT(r2["pairs"]["matched_now"].get<int>(), r2["pairs"]["selected"].get<int>());
}

TEST_F(ReconBlockTest, AFeaturelessPhotoIsReportedAndLeftOut) {
  // 12 photos of the survey, one of them replaced by a blank grey frame (a
  // photo of the sky): the run goes on without it and names it.
  const std::string d = dir_.string();
  fs::create_directories(dir_ / "blank" / "images");
  std::vector<fs::path> photos;
  for (const auto& entry : fs::directory_iterator(dir_ / "flight" / "images")) {
    photos.push_back(entry.path());
  }
  std::sort(photos.begin(), photos.end());
  for (int i = 0; i < 12; ++i) {
    fs::copy_file(photos[i], dir_ / "blank" / "images" / photos[i].filename());
  }
  const std::string blank = photos[5].filename().string();
  ASSERT_TRUE(WriteImage(Image(640, 480, 3, 128), dir_ / "blank" / "images" / blank).ok());
  const CliResult run = RunCli("recon --images " + d + "/blank/images --poses " + d +
                               "/flight/sparse --out " + d + "/blank/out");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_THAT(run.err, HasSubstr("found no features in"));
  const nlohmann::json report = Report(dir_ / "blank" / "out");
  EXPECT_EQ(report["images"]["total"], 12);
  EXPECT_EQ(report["images"]["featureless"], nlohmann::json::array({blank}));
  EXPECT_EQ(report["images"]["registered"], 11);
  const auto model = ReadColmapModel(dir_ / "blank" / "out" / "sparse");
  ASSERT_TRUE(model.ok()) << model.status().ToString();
  for (const auto& [id, image] : model->images) EXPECT_NE(image.name, blank);
}

}  // namespace
}  // namespace scanplan
