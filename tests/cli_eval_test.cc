// `scanplan eval coverage|recon`, run as a user runs them: a unit cube
// scene and a COLMAP model written by the test, known answers, bad inputs.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <numbers>
#include <string>
#include <vector>

#include "cli_runner.h"
#include "scanplan/geometry/camera.h"
#include "scanplan/geometry/drone_pose.h"
#include "scanplan/geometry/primitives.h"
#include "scanplan/io/colmap_model.h"
#include "scanplan/io/mesh_io.h"

namespace scanplan {
namespace {

namespace fs = std::filesystem;
using ::scanplan::testing::CliResult;
using ::scanplan::testing::RunCli;
using ::testing::HasSubstr;

constexpr double kDegToRad = std::numbers::pi / 180.0;

nlohmann::json Json(const CliResult& result) {
  EXPECT_EQ(result.exit_code, 0) << result.err;
  return result.exit_code == 0 ? nlohmann::json::parse(result.out) : nlohmann::json::object();
}

class CliEvalTest : public ::scanplan::testing::CliTest {
 protected:
  // The unit cube centred at the origin (6 faces of 1 m^2) as PLY.
  fs::path WriteCube() {
    const fs::path path = dir_ / "cube.ply";
    EXPECT_TRUE(
        WritePly(MakeBox(Eigen::Vector3d(-0.5, -0.5, -0.5), Eigen::Vector3d(0.5, 0.5, 0.5)), path)
            .ok());
    return path;
  }

  // A COLMAP model (TXT) of sim640 cameras at the 1 cm GSD distance
  // (5.5426 m) from the centre of the cube's +x face, in the horizontal
  // plane at the given azimuths from its normal, looking at it; and 3D
  // points at `points`.
  fs::path WriteModel(const std::string& name, const std::vector<double>& azimuths_deg,
                      const std::vector<Eigen::Vector3d>& points = {}) {
    const Camera camera = Camera::FromHorizontalFov(640, 480, 60.0 * kDegToRad);
    ColmapModel model;
    EXPECT_TRUE(model.AddCamera(1, camera).ok());
    const Eigen::Vector3d face_centre(0.5, 0.0, 0.0);
    for (size_t i = 0; i < azimuths_deg.size(); ++i) {
      const double a = azimuths_deg[i] * kDegToRad;
      const Eigen::Vector3d position =
          face_centre + camera.DistanceForGsd(0.01) * Eigen::Vector3d(std::cos(a), std::sin(a), 0);
      const YawPitch yaw_pitch = YawPitchFromDirection(face_centre - position);
      EXPECT_TRUE(
          model
              .AddImage(ColmapImage{.image_id = static_cast<uint32_t>(i + 1),
                                    .name = "photo" + std::to_string(i) + ".png",
                                    .camera_id = 1,
                                    .cam_from_world = CamFromWorldFromYawPitch(
                                        position, yaw_pitch.yaw_deg, yaw_pitch.gimbal_pitch_deg)})
              .ok());
    }
    for (size_t i = 0; i < points.size(); ++i) {
      EXPECT_TRUE(model.AddPoint3d({.point3d_id = i + 1, .xyz = points[i]}).ok());
    }
    const fs::path path = dir_ / name;
    EXPECT_TRUE(WriteColmapModel(model, path, ColmapFormat::kText).ok());
    return path;
  }
};

// Two cameras 10 degrees apart cover the +x face: 1 of the 5 coverable
// m^2 (the bottom face is uncoverable: no viewpoint below the scene).
TEST_F(CliEvalTest, CoverageOfACubeFace) {
  const fs::path cube = WriteCube();
  const fs::path model = WriteModel("two", {-5.0, 5.0});
  const nlohmann::json json =
      Json(RunCli("eval coverage --json --scene " + cube.string() + " --cameras " + model.string() +
                  " --gsd 0.01 --spacing 0.1"));
  EXPECT_EQ(json["views"], 2);
  EXPECT_EQ(json["samples"], 600);
  EXPECT_EQ(json["covered_samples"], 100);
  EXPECT_EQ(json["coverable_samples"], 500);
  EXPECT_DOUBLE_EQ(json["covered_of_coverable"].get<double>(), 0.2);
  EXPECT_NEAR(json["total_area_m2"].get<double>(), 6.0, 1e-9);
  EXPECT_NEAR(json["coverable_area_m2"].get<double>(), 5.0, 1e-9);
  EXPECT_NEAR(json["covered_area_m2"].get<double>(), 1.0, 1e-9);
  // One material (a PLY has no others): its row is the whole figure.
  ASSERT_EQ(json["materials"].size(), 1u);
  EXPECT_EQ(json["materials"][0]["samples"], 600);
  EXPECT_EQ(json["materials"][0]["covered_samples"], 100);
  EXPECT_DOUBLE_EQ(json["materials"][0]["covered_of_coverable"].get<double>(), 0.2);

  const fs::path labels = dir_ / "labels.ply";
  const CliResult line =
      RunCli("eval coverage --scene " + cube.string() + " --cameras " + model.string() +
             " --gsd 0.01 --spacing 0.1 --labels " + labels.string());
  EXPECT_EQ(line.exit_code, 0) << line.err;
  EXPECT_THAT(line.out, HasSubstr("eval coverage: 20.0 % covered"));
  EXPECT_THAT(line.out, HasSubstr("of 5.0 m^2 coverable"));
  EXPECT_THAT(line.out, HasSubstr(": 20.0 % of 5.0 m^2 coverable (600 samples)"));
  StatusOr<PointCloud> cloud = ReadPointCloud(labels);
  ASSERT_TRUE(cloud.ok()) << cloud.status().ToString();
  EXPECT_EQ(cloud->size(), 600u);
}

// One camera only: seen, not covered.
TEST_F(CliEvalTest, OneCameraCoversNothing) {
  const nlohmann::json json =
      Json(RunCli("eval coverage --json --scene " + WriteCube().string() + " --cameras " +
                  WriteModel("one", {0.0}).string() + " --gsd 0.01 --spacing 0.1"));
  EXPECT_EQ(json["covered_samples"], 0);
  EXPECT_EQ(json["seen_samples"], 100);
}

// The cube inside a closed 20 m box, one camera 1 km away (it sees
// nothing at 1 cm). --roi keeps only the cube's +x face (its triangles'
// centroids are the only ones with x in [0.2, 1]): coverable from inside
// the box. --reach-from a take-off point outside the box: no flight gets
// in, so nothing is coverable.
TEST_F(CliEvalTest, CoverageInTheRoiFromWhereAFlightReaches) {
  TriangleMesh scene = MakeBox(Eigen::Vector3d(-0.5, -0.5, -0.5), Eigen::Vector3d(0.5, 0.5, 0.5));
  scene.Append(MakeBox(Eigen::Vector3d(-10, -10, -10), Eigen::Vector3d(10, 10, 10)));
  const fs::path scene_path = dir_ / "boxed.ply";
  ASSERT_TRUE(WritePly(scene, scene_path).ok());
  ColmapModel model;
  const Camera camera = Camera::FromHorizontalFov(640, 480, 60.0 * kDegToRad);
  ASSERT_TRUE(model.AddCamera(1, camera).ok());
  ASSERT_TRUE(model
                  .AddImage(ColmapImage{.image_id = 1,
                                        .name = "far.png",
                                        .camera_id = 1,
                                        .cam_from_world = CamFromWorldFromYawPitch(
                                            Eigen::Vector3d(1000, 0, 0), 270.0, 0.0)})
                  .ok());
  const fs::path model_path = dir_ / "far";
  ASSERT_TRUE(WriteColmapModel(model, model_path, ColmapFormat::kText).ok());
  const std::string base = "eval coverage --json --scene " + scene_path.string() + " --cameras " +
                           model_path.string() +
                           " --gsd 0.01 --spacing 0.1 --roi '0.2,-1;1,-1;1,1;0.2,1'";
  const nlohmann::json inside = Json(RunCli(base));
  EXPECT_EQ(inside["samples"], 100);
  EXPECT_EQ(inside["coverable_samples"], 100);
  EXPECT_EQ(inside["covered_samples"], 0);
  const nlohmann::json reach = Json(RunCli(base + " --reach-from=-15,0,0"));
  EXPECT_EQ(reach["samples"], 100);
  EXPECT_EQ(reach["coverable_samples"], 0);
  // --reach-from needs --roi; a take-off point too near the box is named.
  const std::string no_roi = "eval coverage --scene " + scene_path.string() + " --cameras " +
                             model_path.string() + " --gsd 0.01 --reach-from=-15,0,0";
  const CliResult missing = RunCli(no_roi);
  EXPECT_EQ(missing.exit_code, 1);
  EXPECT_THAT(missing.err, HasSubstr("--reach-from needs --roi"));
  const CliResult near = RunCli(base + " --reach-from=-11,0,0");
  EXPECT_EQ(near.exit_code, 1);
  EXPECT_THAT(near.err, HasSubstr("--reach-from"));
  EXPECT_THAT(near.err, HasSubstr("closer than --clearance"));
}

TEST_F(CliEvalTest, CoverageBadInput) {
  const fs::path cube = WriteCube();
  const fs::path model = WriteModel("two", {-5.0, 5.0});
  {
    const CliResult r = RunCli("eval coverage --scene " + (dir_ / "nothing.obj").string() +
                               " --cameras " + model.string() + " --gsd 0.01");
    EXPECT_EQ(r.exit_code, 1);
    EXPECT_THAT(r.err, HasSubstr("--scene"));
    EXPECT_THAT(r.err, HasSubstr("nothing.obj"));
  }
  {
    const CliResult r = RunCli("eval coverage --scene " + cube.string() + " --cameras " +
                               (dir_ / "no_model").string() + " --gsd 0.01");
    EXPECT_EQ(r.exit_code, 1);
    EXPECT_THAT(r.err, HasSubstr("--cameras"));
    EXPECT_THAT(r.err, HasSubstr("no_model"));
  }
  {
    const CliResult r = RunCli("eval coverage --scene " + cube.string() + " --cameras " +
                               WriteModel("empty", {}).string() + " --gsd 0.01");
    EXPECT_EQ(r.exit_code, 1);
    EXPECT_THAT(r.err, HasSubstr("the model has no images"));
  }
  {
    const CliResult r = RunCli("eval coverage --scene " + cube.string() + " --cameras " +
                               model.string() + " --gsd 0");
    EXPECT_EQ(r.exit_code, 1);
    EXPECT_THAT(r.err, HasSubstr("--gsd = 0 must be > 0"));
  }
  {
    const CliResult r = RunCli("eval coverage --scene " + cube.string() + " --cameras " +
                               model.string() + " --gsd 0.01 --spacing 0");
    EXPECT_EQ(r.exit_code, 1);
    EXPECT_THAT(r.err, HasSubstr("--spacing = 0"));
  }
  {
    const CliResult r = RunCli("eval coverage --scene " + cube.string() + " --cameras " +
                               model.string() + " --gsd 0.01 --max-incidence 95");
    EXPECT_EQ(r.exit_code, 1);
    EXPECT_THAT(r.err, HasSubstr("--max-incidence = 95"));
  }
  // Usage errors: no subcommand, a required option missing.
  EXPECT_EQ(RunCli("eval").exit_code, 2);
  EXPECT_EQ(
      RunCli("eval coverage --scene " + cube.string() + " --cameras " + model.string()).exit_code,
      2);
}

// Points 0 and 0.1 m off the cube: accuracy mean 0.05 m. The cube against
// itself: complete at every threshold.
TEST_F(CliEvalTest, ReconOfACube) {
  const fs::path cube = WriteCube();
  const fs::path model =
      WriteModel("points", {0.0}, {Eigen::Vector3d(0.5, 0.0, 0.0), Eigen::Vector3d(0.6, 0.1, 0.2)});
  const nlohmann::json points =
      Json(RunCli("eval recon --json --scene " + cube.string() + " --model " + model.string()));
  EXPECT_EQ(points["kind"], "model");
  EXPECT_EQ(points["accuracy_m"]["count"], 2);
  EXPECT_NEAR(points["accuracy_m"]["mean"].get<double>(), 0.05, 1e-6);
  EXPECT_NEAR(points["accuracy_m"]["max"].get<double>(), 0.1, 1e-6);
  EXPECT_EQ(points["thresholds"].size(), 4u);  // the defaults

  const nlohmann::json mesh =
      Json(RunCli("eval recon --json --scene " + cube.string() + " --mesh " + cube.string() +
                  " --thresholds 0.01,0.1 --spacing 0.1"));
  EXPECT_EQ(mesh["kind"], "mesh");
  ASSERT_EQ(mesh["thresholds"].size(), 2u);
  EXPECT_EQ(mesh["thresholds"][0]["threshold_m"], 0.01);
  EXPECT_EQ(mesh["thresholds"][0]["completeness"], 1.0);
  EXPECT_EQ(mesh["thresholds"][1]["precision"], 1.0);
  EXPECT_EQ(mesh["truth_samples"], 600);
  EXPECT_LT(mesh["accuracy_m"]["max"].get<double>(), 1e-6);

  const fs::path cloud = dir_ / "cloud.ply";
  PointCloud pc;
  pc.positions = {Eigen::Vector3d(-0.5, 0.0, 0.0)};
  ASSERT_TRUE(WritePly(pc, cloud).ok());
  const CliResult line = RunCli("eval recon --scene " + cube.string() + " --points " +
                                cloud.string() + " --thresholds 0.05");
  EXPECT_EQ(line.exit_code, 0) << line.err;
  EXPECT_THAT(line.out, HasSubstr("eval recon: accuracy mean 0.0000 m"));
  EXPECT_THAT(line.out, HasSubstr("(1 cloud points)"));
}

TEST_F(CliEvalTest, ReconBadInput) {
  const fs::path cube = WriteCube();
  {
    const CliResult r = RunCli("eval recon --scene " + cube.string());
    EXPECT_EQ(r.exit_code, 1);
    EXPECT_THAT(r.err, HasSubstr("give exactly one reconstruction"));
  }
  {
    const CliResult r = RunCli("eval recon --scene " + cube.string() + " --mesh " + cube.string() +
                               " --points " + cube.string());
    EXPECT_EQ(r.exit_code, 1);
    EXPECT_THAT(r.err, HasSubstr("(2 given)"));
  }
  {
    const CliResult r = RunCli("eval recon --scene " + cube.string() + " --mesh " + cube.string() +
                               " --thresholds 0.1,abc");
    EXPECT_EQ(r.exit_code, 1);
    EXPECT_THAT(r.err, HasSubstr("--thresholds"));
    EXPECT_THAT(r.err, HasSubstr("abc"));
  }
  {
    const CliResult r = RunCli("eval recon --scene " + cube.string() + " --mesh " + cube.string() +
                               " --thresholds 0.2,0.1");
    EXPECT_EQ(r.exit_code, 1);
    EXPECT_THAT(r.err, HasSubstr("ascending"));
  }
  {
    const CliResult r = RunCli("eval recon --scene " + cube.string() + " --model " +
                               WriteModel("no_points", {0.0}).string());
    EXPECT_EQ(r.exit_code, 1);
    EXPECT_THAT(r.err, HasSubstr("reconstruction has no points"));
  }
  {
    const CliResult r = RunCli("eval recon --scene " + cube.string() + " --mesh " +
                               (dir_ / "missing.ply").string());
    EXPECT_EQ(r.exit_code, 1);
    EXPECT_THAT(r.err, HasSubstr("--mesh"));
    EXPECT_THAT(r.err, HasSubstr("missing.ply"));
  }
}

}  // namespace
}  // namespace scanplan
