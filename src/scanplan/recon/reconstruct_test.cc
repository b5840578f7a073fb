#include "scanplan/recon/reconstruct.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>

#include "scanplan/geometry/drone_pose.h"
#include "scanplan/io/image_io.h"
#include "scanplan/util/random.h"

namespace scanplan {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

// Bad input is rejected before COLMAP runs and before anything is written;
// the runs themselves are tested end to end in tests/recon_*_test.cc.
class ReconstructTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("scanplan_reconstruct_" +
            std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(dir_);
    fs::create_directories(dir_ / "images");
    fs::create_directories(dir_ / "out" / "sparse");
    std::ofstream(dir_ / "out" / "keep.txt") << "earlier result\n";
    std::ofstream(dir_ / "out" / "sparse" / "cameras.txt") << "# earlier model\n";
  }
  void TearDown() override { fs::remove_all(dir_); }

  void AddPhoto(const std::string& name, int width = 64, int height = 48) {
    ASSERT_TRUE(WriteImage(Image(width, height, 3, 128), dir_ / "images" / name).ok());
  }
  // A COLMAP model with a pose for each named photo.
  fs::path PosesFor(const std::vector<std::string>& names, int width = 64, int height = 48) {
    ColmapModel model;
    const auto camera =
        Camera::Create(CameraModelId::kPinhole, width, height, {50, 50, width / 2.0, height / 2.0});
    EXPECT_TRUE(model.AddCamera(1, *camera).ok());
    for (size_t i = 0; i < names.size(); ++i) {
      EXPECT_TRUE(model
                      .AddImage({.image_id = static_cast<uint32_t>(i + 1),
                                 .name = names[i],
                                 .camera_id = 1,
                                 .cam_from_world = CamFromWorldFromYawPitch(
                                     Eigen::Vector3d(2.0 * i, 0, 20), 0, -90)})
                      .ok());
    }
    const fs::path path = dir_ / "poses";
    fs::create_directories(path);
    EXPECT_TRUE(WriteColmapModel(model, path, ColmapFormat::kText).ok());
    return path;
  }
  ReconInput Input(const fs::path& poses = {}) const {
    return {.images_dir = dir_ / "images", .poses_model = poses, .out_dir = dir_ / "out"};
  }
  // Nothing that was in the output folder is lost or changed.
  void ExpectOutputUntouched() const {
    std::ifstream keep(dir_ / "out" / "keep.txt");
    std::string line;
    std::getline(keep, line);
    EXPECT_EQ(line, "earlier result");
    EXPECT_TRUE(fs::exists(dir_ / "out" / "sparse" / "cameras.txt"));
    EXPECT_FALSE(fs::exists(dir_ / "out" / "database.db"));
    EXPECT_FALSE(fs::exists(dir_ / "out" / "report.json"));
  }

  fs::path dir_;
};

TEST_F(ReconstructTest, DefaultsAreValid) { EXPECT_TRUE(ReconOptions{}.Check().ok()); }

TEST_F(ReconstructTest, BadOptionsNameTheField) {
  EXPECT_THAT(ReconOptions{.exhaustive_max_images = 1}.Check().message(),
              HasSubstr("ReconOptions::exhaustive_max_images = 1"));
  EXPECT_THAT(ReconOptions{.max_image_size = 10}.Check().message(),
              HasSubstr("ReconOptions::max_image_size = 10"));
  EXPECT_THAT(ReconOptions{.min_registered_fraction = 0}.Check().message(),
              HasSubstr("ReconOptions::min_registered_fraction = 0"));
  const Status gps_known =
      ReconOptions{.pose_source = PoseSource::kGpsExif, .mode = ReconMode::kKnownPoses}.Check();
  EXPECT_EQ(gps_known.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(gps_known.message(), HasSubstr("positions only"));
}

TEST_F(ReconstructTest, NoPhotosIsAnError) {
  const auto result = Reconstruct(Input(PosesFor({})), {});
  ASSERT_FALSE(result.ok());
  EXPECT_EQ(result.status().code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(result.status().message(), HasSubstr("holds no photos"));
  ExpectOutputUntouched();
}

TEST_F(ReconstructTest, MissingImageFolderIsNotFound) {
  ReconInput input = Input(PosesFor({}));
  input.images_dir = dir_ / "no_such_folder";
  const auto result = Reconstruct(input, {});
  ASSERT_FALSE(result.ok());
  EXPECT_EQ(result.status().code(), StatusCode::kNotFound);
  EXPECT_THAT(result.status().message(), HasSubstr("no_such_folder"));
}

TEST_F(ReconstructTest, UnreadablePhotoIsNamed) {
  AddPhoto("a.jpg");
  std::ofstream(dir_ / "images" / "b.jpg") << "not a jpeg";
  const auto result = Reconstruct(Input(PosesFor({"a.jpg", "b.jpg"})), {});
  ASSERT_FALSE(result.ok());
  EXPECT_THAT(result.status().message(), HasSubstr("b.jpg"));
  ExpectOutputUntouched();
}

TEST_F(ReconstructTest, PhotosOfDifferentSizesAreAnError) {
  AddPhoto("a.jpg");
  AddPhoto("b.jpg", 32, 24);
  const auto result = Reconstruct(Input(PosesFor({"a.jpg", "b.jpg"})), {});
  ASSERT_FALSE(result.ok());
  EXPECT_EQ(result.status().code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(result.status().message(), HasSubstr("b.jpg: is 32 x 24 px but a.jpg is 64 x 48"));
  ExpectOutputUntouched();
}

TEST_F(ReconstructTest, PhotoWithoutAPoseIsAnErrorWithKnownPoses) {
  AddPhoto("a.jpg");
  AddPhoto("b.jpg");
  const auto result = Reconstruct(Input(PosesFor({"a.jpg"})), {});
  ASSERT_FALSE(result.ok());
  EXPECT_EQ(result.status().code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(result.status().message(), HasSubstr("b.jpg: has no pose in"));
  ExpectOutputUntouched();
}

TEST_F(ReconstructTest, CameraOfAnotherSizeIsAnError) {
  AddPhoto("a.jpg");
  const auto result = Reconstruct(Input(PosesFor({"a.jpg"}, 640, 480)), {});
  ASSERT_FALSE(result.ok());
  EXPECT_THAT(result.status().message(), HasSubstr("the camera is 640 x 480 px"));
  ExpectOutputUntouched();
}

TEST_F(ReconstructTest, GpsModeNeedsGeotaggedPhotos) {
  AddPhoto("a.png");  // stb writes no EXIF
  const auto result =
      Reconstruct(Input(), {.pose_source = PoseSource::kGpsExif, .mode = ReconMode::kSfm});
  ASSERT_FALSE(result.ok());
  EXPECT_EQ(result.status().code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(result.status().message(), HasSubstr("a.png"));
  EXPECT_THAT(result.status().message(), HasSubstr("--gps-exif needs every photo geotagged"));
  ExpectOutputUntouched();
}

TEST_F(ReconstructTest, MissingColmapIsUnavailableAndKeepsEarlierResults) {
  AddPhoto("a.jpg");
  AddPhoto("b.jpg");
  ReconOptions options;
  options.colmap.executable = "no_such_colmap_program";
  const auto result = Reconstruct(Input(PosesFor({"a.jpg", "b.jpg"})), options);
  ASSERT_FALSE(result.ok());
  EXPECT_EQ(result.status().code(), StatusCode::kUnavailable);
  EXPECT_THAT(result.status().message(), HasSubstr("install_deps.sh"));
  ExpectOutputUntouched();
}

// Photos of unrelated random noise: SIFT finds features, but nothing
// matches geometrically, so the mapper registers nothing. Runs COLMAP
// (seconds: 3 small photos).
TEST_F(ReconstructTest, TooFewRegisteredIsFailedPreconditionAndKeepsEarlierResults) {
  const std::vector<std::string> names = {"a.png", "b.png", "c.png"};
  Random random(7);
  for (const std::string& name : names) {
    Image noise(160, 120, 3);
    for (uint8_t& value : noise.pixels) value = static_cast<uint8_t>(random.UniformInt(256));
    ASSERT_TRUE(WriteImage(noise, dir_ / "images" / name).ok());
  }
  const fs::path poses = PosesFor(names, 160, 120);
  ReconOptions options{.mode = ReconMode::kSfm};
  if (!ColmapRunner::Create({.log_dir = dir_ / "probe"}).ok()) GTEST_FAIL() << "no colmap";
  const auto result = Reconstruct(Input(poses), options);
  ASSERT_FALSE(result.ok());
  EXPECT_EQ(result.status().code(), StatusCode::kFailedPrecondition);
  EXPECT_THAT(result.status().message(), HasSubstr("registered no images"));
  EXPECT_THAT(result.status().message(), HasSubstr("work-in-progress"));  // where the logs are
  // The earlier results are untouched (the database is new, and kept).
  std::ifstream keep(dir_ / "out" / "keep.txt");
  std::string line;
  std::getline(keep, line);
  EXPECT_EQ(line, "earlier result");
  EXPECT_TRUE(fs::exists(dir_ / "out" / "sparse" / "cameras.txt"));
  EXPECT_FALSE(fs::exists(dir_ / "out" / "report.json"));
}

TEST_F(ReconstructTest, SummarizeGivesQuantiles) {
  const DistanceSummary s = Summarize({4, 1, 3, 2, 5});
  EXPECT_EQ(s.count, 5);
  EXPECT_DOUBLE_EQ(s.mean, 3);
  EXPECT_DOUBLE_EQ(s.median, 3);
  EXPECT_DOUBLE_EQ(s.p90, 4.6);  // 0.9 * 4 = 3.6 -> between 4 and 5
  EXPECT_DOUBLE_EQ(s.max, 5);
  EXPECT_EQ(Summarize({}).count, 0);
}

TEST_F(ReconstructTest, PoseErrorsMatchImagesByName) {
  const auto camera = Camera::Create(CameraModelId::kPinhole, 64, 48, {50, 50, 32, 24});
  ColmapModel truth, model;
  ASSERT_TRUE(truth.AddCamera(1, *camera).ok());
  ASSERT_TRUE(model.AddCamera(1, *camera).ok());
  ASSERT_TRUE(truth
                  .AddImage({.image_id = 1,
                             .name = "a",
                             .camera_id = 1,
                             .cam_from_world = CamFromWorldFromYawPitch({0, 0, 10}, 0, -90)})
                  .ok());
  ASSERT_TRUE(truth
                  .AddImage({.image_id = 2,
                             .name = "b",
                             .camera_id = 1,
                             .cam_from_world = CamFromWorldFromYawPitch({5, 0, 10}, 0, -90)})
                  .ok());
  // Same names, other ids; "a" 0.3 m off and yawed 10 degrees; "c" has no truth.
  ASSERT_TRUE(model
                  .AddImage({.image_id = 7,
                             .name = "a",
                             .camera_id = 1,
                             .cam_from_world = CamFromWorldFromYawPitch({0, 0.3, 10}, 10, -90)})
                  .ok());
  ASSERT_TRUE(model
                  .AddImage({.image_id = 8,
                             .name = "c",
                             .camera_id = 1,
                             .cam_from_world = CamFromWorldFromYawPitch({9, 9, 9}, 0, -90)})
                  .ok());
  const auto [centers, rotations] = PoseErrors(model, truth);
  EXPECT_EQ(centers.count, 1);
  EXPECT_NEAR(centers.max, 0.3, 1e-12);
  EXPECT_NEAR(rotations.max, 10.0, 1e-9);
}

}  // namespace
}  // namespace scanplan
