#include "scanplan/io/colmap_model.h"

#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <vector>

namespace scanplan {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

const fs::path kGolden = fs::path(SCANPLAN_TEST_DATA_DIR) / "colmap";
constexpr const char* kColmap = "/usr/bin/colmap";
const std::vector<std::string> kTextFiles = {"cameras.txt", "images.txt", "points3D.txt"};
const std::vector<std::string> kBinaryFiles = {"cameras.bin", "images.bin", "points3D.bin"};

std::string ReadBytes(const fs::path& path) {
  std::ifstream file(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(file), std::istreambuf_iterator<char>());
}

void WriteBytes(const fs::path& path, const std::string& data) {
  fs::create_directories(path.parent_path());
  // Replacing beats truncating, which on ext4 flushes the old data (ms each).
  fs::remove(path);
  std::ofstream file(path, std::ios::binary);
  file.write(data.data(), static_cast<std::streamsize>(data.size()));
}

// Overwrites `size` bytes at `offset` with the little-endian `value`.
template <typename T>
void Patch(std::string* data, size_t offset, T value) {
  for (size_t i = 0; i < sizeof(T); ++i) {
    (*data)[offset + i] = static_cast<char>((static_cast<uint64_t>(value) >> (8 * i)) & 0xFF);
  }
}

// ---- model comparison

::testing::AssertionResult SameCamera(const Camera& a, const Camera& b) {
  if (a.model != b.model || a.width != b.width || a.height != b.height || a.params != b.params) {
    return ::testing::AssertionFailure() << a.ToString() << " != " << b.ToString();
  }
  return ::testing::AssertionSuccess();
}

::testing::AssertionResult SameImage(const ColmapImage& a, const ColmapImage& b,
                                     double rotation_tolerance) {
  auto failure = [&] { return ::testing::AssertionFailure() << "image " << a.image_id << ": "; };
  if (a.image_id != b.image_id || a.name != b.name || a.camera_id != b.camera_id) {
    return failure() << "id/name/camera differ: " << b.image_id << " " << b.name << " "
                     << b.camera_id;
  }
  if ((a.cam_from_world.rotation.coeffs() - b.cam_from_world.rotation.coeffs())
              .cwiseAbs()
              .maxCoeff() > rotation_tolerance ||
      a.cam_from_world.translation != b.cam_from_world.translation) {
    return failure() << "pose differs";
  }
  if (a.points2d.size() != b.points2d.size()) return failure() << "number of points2D differs";
  for (size_t i = 0; i < a.points2d.size(); ++i) {
    if (a.points2d[i].xy != b.points2d[i].xy ||
        a.points2d[i].point3d_id != b.points2d[i].point3d_id) {
      return failure() << "point2D " << i << " differs";
    }
  }
  return ::testing::AssertionSuccess();
}

::testing::AssertionResult SamePoint(const ColmapPoint3d& a, const ColmapPoint3d& b) {
  if (a.point3d_id != b.point3d_id || a.xyz != b.xyz || a.rgb != b.rgb || a.error != b.error ||
      a.track != b.track) {
    return ::testing::AssertionFailure() << "point3D " << a.point3d_id << " differs";
  }
  return ::testing::AssertionSuccess();
}

// Same (id, record) pairs, compared with `same`; in the same order when
// `ordered`.
template <typename Id, typename Record, typename Same>
::testing::AssertionResult SameRecords(const ColmapRecords<Id, Record>& a,
                                       const ColmapRecords<Id, Record>& b, bool ordered,
                                       std::string_view kind, Same same) {
  if (a.size() != b.size()) {
    return ::testing::AssertionFailure()
           << kind << " counts differ: " << a.size() << " vs " << b.size();
  }
  for (size_t i = 0; i < a.size(); ++i) {
    const auto& [id, record] = a.at(i);
    if (ordered && b.at(i).first != id) {
      return ::testing::AssertionFailure() << kind << " order differs at " << i;
    }
    const Record* other = b.Find(id);
    if (other == nullptr) return ::testing::AssertionFailure() << kind << " " << id << " missing";
    if (auto result = same(record, *other); !result) return result;
  }
  return ::testing::AssertionSuccess();
}

// Same records, exactly (quaternions within `rotation_tolerance`); in the
// same order when `ordered`.
::testing::AssertionResult SameModel(const ColmapModel& a, const ColmapModel& b, bool ordered,
                                     double rotation_tolerance = 0.0) {
  if (auto result = SameRecords(a.cameras, b.cameras, ordered, "camera", SameCamera); !result) {
    return result;
  }
  const auto same_image = [rotation_tolerance](const ColmapImage& x, const ColmapImage& y) {
    return SameImage(x, y, rotation_tolerance);
  };
  if (auto result = SameRecords(a.images, b.images, ordered, "image", same_image); !result) {
    return result;
  }
  return SameRecords(a.points3d, b.points3d, ordered, "point3D", SamePoint);
}

// A model built by hand: three camera models, an image without points2D,
// awkward doubles (1/3, 1e-7, -1e3), a point with an empty track.
ColmapModel MakeModel() {
  ColmapModel model;
  EXPECT_TRUE(model
                  .AddCamera(7, Camera{.model = CameraModelId::kOpenCv,
                                       .width = 1000,
                                       .height = 750,
                                       .params = {800, 810, 500, 375, -0.1, 0.01, 0.001, -0.002}})
                  .ok());
  EXPECT_TRUE(model
                  .AddCamera(3, Camera{.model = CameraModelId::kSimplePinhole,
                                       .width = 320,
                                       .height = 240,
                                       .params = {300, 160, 120}})
                  .ok());
  EXPECT_TRUE(model
                  .AddCamera(5, Camera{.model = CameraModelId::kRadial,
                                       .width = 640,
                                       .height = 480,
                                       .params = {600, 320, 240, 0.05, -0.01}})
                  .ok());
  ColmapImage image10{.image_id = 10,
                      .name = "flight/IMG_0010.JPG",
                      .camera_id = 7,
                      .cam_from_world = {.rotation = Eigen::Quaterniond(Eigen::AngleAxisd(
                                             0.3, Eigen::Vector3d(1, 2, 3).normalized())),
                                         .translation = Eigen::Vector3d(1.5, -2.25, 10)},
                      .points2d = {{.xy = {10.5, 20.25}},
                                   {.xy = {0.1, 1e-7}},
                                   {.xy = {999.999, 749.5}},
                                   {.xy = {1.0 / 3.0, 2.0 / 3.0}}}};
  ColmapImage image2{.image_id = 2,
                     .name = "b.png",
                     .camera_id = 3,
                     .points2d = {{.xy = {1, 2}}, {.xy = {3, 4}}, {.xy = {5, 6}}}};
  ColmapImage image30{.image_id = 30, .name = "empty.jpg", .camera_id = 5};
  EXPECT_TRUE(model.AddImage(image10).ok());
  EXPECT_TRUE(model.AddImage(image2).ok());
  EXPECT_TRUE(model.AddImage(image30).ok());
  EXPECT_TRUE(model
                  .AddPoint3dWithTrack({.point3d_id = 100,
                                        .xyz = {1, 2, 3},
                                        .rgb = {255, 128, 0},
                                        .error = 0.5,
                                        .track = {{10, 0}, {2, 1}}})
                  .ok());
  EXPECT_TRUE(
      model
          .AddPoint3dWithTrack(
              {.point3d_id = 7, .xyz = {-1e3, 0.1, 1e-9}, .error = 1.0 / 3.0, .track = {{10, 2}}})
          .ok());
  EXPECT_TRUE(model.AddPoint3dWithTrack({.point3d_id = 55, .xyz = {0, 0, 1}, .error = -1}).ok());
  return model;
}

// A minimal valid model: camera 1, image 1 with two points2D, point 1
// (the model kCamerasText, kImagesText and kPointsText describe).
ColmapModel MakeTinyModel() {
  ColmapModel model;
  EXPECT_TRUE(model
                  .AddCamera(1, Camera{.model = CameraModelId::kPinhole,
                                       .width = 640,
                                       .height = 480,
                                       .params = {500, 500, 320, 240}})
                  .ok());
  EXPECT_TRUE(model
                  .AddImage({.image_id = 1,
                             .name = "a.jpg",
                             .camera_id = 1,
                             .points2d = {{.xy = {10, 20}}, {.xy = {30, 40}}}})
                  .ok());
  EXPECT_TRUE(model
                  .AddPoint3dWithTrack({.point3d_id = 1,
                                        .xyz = {0, 0, 5},
                                        .rgb = {255, 0, 0},
                                        .error = 0.5,
                                        .track = {{1, 0}}})
                  .ok());
  return model;
}

class ColmapModelTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    // A parameterised test's name holds a '/'; one folder per test, not a
    // folder of folders that TearDown would leave behind.
    std::string name = info->name();
    std::replace(name.begin(), name.end(), '/', '_');
    dir_ =
        fs::temp_directory_path() / ("scanplan_colmap_" + std::to_string(::getpid()) + "_" + name);
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  // Writes a TXT model folder from the contents of its three files.
  fs::path WriteTextModel(const std::string& cameras, const std::string& images,
                          const std::string& points, const std::string& name = "model") {
    fs::path model_dir = dir_ / name;
    WriteBytes(model_dir / "cameras.txt", cameras);
    WriteBytes(model_dir / "images.txt", images);
    WriteBytes(model_dir / "points3D.txt", points);
    return model_dir;
  }
  // Copies the golden BIN model and replaces one file's bytes.
  fs::path WriteBinaryModel(const std::string& file, const std::string& data,
                            const std::string& name = "model") {
    fs::path model_dir = dir_ / name;
    fs::create_directories(model_dir);
    for (const std::string& golden : kBinaryFiles) {
      fs::copy_file(kGolden / "bin" / golden, model_dir / golden,
                    fs::copy_options::overwrite_existing);
    }
    WriteBytes(model_dir / file, data);
    return model_dir;
  }

  static void ExpectSameFiles(const fs::path& a, const fs::path& b,
                              const std::vector<std::string>& names) {
    for (const std::string& name : names) {
      const std::string bytes_a = ReadBytes(a / name);
      ASSERT_FALSE(bytes_a.empty()) << (a / name);
      EXPECT_EQ(bytes_a, ReadBytes(b / name)) << name << " differs between " << a << " and " << b;
    }
  }

  fs::path dir_;
};

// Valid TXT model pieces for the bad-input tests. The image lines start at
// line 5 of images.txt, so the second image is on line 7.
const std::string kCamerasText = "# comment\n1 PINHOLE 640 480 500 500 320 240\n";
const std::string kImagesHeader =
    "# Image list with two lines of data per image:\n"
    "#   IMAGE_ID, QW, QX, QY, QZ, TX, TY, TZ, CAMERA_ID, NAME\n"
    "#   POINTS2D[] as (X, Y, POINT3D_ID)\n"
    "# Number of images: 1\n";
const std::string kImagesText = kImagesHeader + "1 1 0 0 0 0 0 0 1 a.jpg\n10 20 1 30 40 -1\n";
const std::string kPointsText = "1 0 0 5 255 0 0 0.5 1 0\n";

// ---------------------------------------------------------------- golden files

TEST_F(ColmapModelTest, ReadsColmapWrittenText) {
  StatusOr<ColmapModel> model = ReadColmapModelText(kGolden / "txt");
  ASSERT_TRUE(model.ok()) << model.status().ToString();
  // COLMAP wrote the records in reverse order of the hand-written input.
  ASSERT_EQ(model->cameras.size(), 2u);
  EXPECT_EQ(model->cameras.at(0).first, 2u);
  EXPECT_EQ(model->cameras.at(1).first, 1u);
  const Camera* radial = model->FindCamera(2);
  ASSERT_NE(radial, nullptr);
  EXPECT_EQ(radial->model, CameraModelId::kSimpleRadial);
  EXPECT_EQ(radial->width, 800);
  EXPECT_EQ(radial->height, 600);
  EXPECT_EQ(radial->params, (std::vector<double>{700.5, 400, 300, 0.01}));
  EXPECT_EQ(model->FindCamera(9), nullptr);

  ASSERT_EQ(model->images.size(), 3u);
  EXPECT_EQ(model->images.at(0).first, 3u);
  const ColmapImage* image3 = model->FindImage(3);
  ASSERT_NE(image3, nullptr);
  EXPECT_EQ(image3->name, "sub/c.png");
  EXPECT_EQ(image3->camera_id, 2u);
  EXPECT_EQ(image3->cam_from_world.rotation.w(), 0.9238795325112867);
  EXPECT_EQ(image3->cam_from_world.rotation.x(), 0.3826834323650898);
  EXPECT_EQ(image3->cam_from_world.translation, Eigen::Vector3d(0.1, -0.2, 3.5));
  ASSERT_EQ(image3->points2d.size(), 4u);
  EXPECT_EQ(image3->points2d[2].xy, Eigen::Vector2d(5, 6));
  EXPECT_FALSE(image3->points2d[2].HasPoint3d());
  EXPECT_EQ(image3->points2d[3].point3d_id, 4u);
  const ColmapImage* image1 = model->FindImage(1);
  ASSERT_NE(image1, nullptr);
  EXPECT_EQ(image1->points2d[1].point3d_id, kInvalidPoint3dId);
  EXPECT_EQ(image1->points2d[2].xy, Eigen::Vector2d(150.125, 50.5));

  ASSERT_EQ(model->points3d.size(), 4u);
  const ColmapPoint3d* point3 = model->FindPoint3d(3);
  ASSERT_NE(point3, nullptr);
  EXPECT_EQ(point3->xyz, Eigen::Vector3d(-0.3333333333333333, 2, 6));
  EXPECT_EQ(point3->rgb, (std::array<uint8_t, 3>{10, 20, 30}));
  EXPECT_EQ(point3->error, 0.1);
  EXPECT_EQ(point3->track, (std::vector<ColmapTrackElement>{{2, 1}, {3, 1}}));
  EXPECT_EQ(model->FindPoint3d(99), nullptr);

  // 7 observations: 2 + 2 + 3 over 3 images, 2 + 2 + 2 + 1 over 4 points.
  EXPECT_EQ(model->NumObservations(), 7u);
  EXPECT_DOUBLE_EQ(model->MeanTrackLength(), 1.75);
  EXPECT_DOUBLE_EQ(model->MeanObservationsPerImage(), 7.0 / 3.0);
  EXPECT_DOUBLE_EQ(model->MeanReprojectionError(), (0.75 + 0.1 + 1.25 + 0.5) / 4);
  EXPECT_TRUE(model->Validate().ok());
}

TEST_F(ColmapModelTest, ColmapWrittenBinaryHoldsTheSameModel) {
  StatusOr<ColmapModel> text = ReadColmapModelText(kGolden / "txt");
  StatusOr<ColmapModel> binary = ReadColmapModelBinary(kGolden / "bin");
  ASSERT_TRUE(text.ok()) << text.status().ToString();
  ASSERT_TRUE(binary.ok()) << binary.status().ToString();
  EXPECT_TRUE(SameModel(*text, *binary, /*ordered=*/true));
}

TEST_F(ColmapModelTest, HandwrittenInputIsTheSameModelInAnotherOrder) {
  StatusOr<ColmapModel> handwritten = ReadColmapModelText(kGolden / "handwritten");
  StatusOr<ColmapModel> colmap = ReadColmapModelText(kGolden / "txt");
  ASSERT_TRUE(handwritten.ok()) << handwritten.status().ToString();
  ASSERT_TRUE(colmap.ok());
  EXPECT_EQ(handwritten->cameras.at(0).first, 1u);
  EXPECT_TRUE(SameModel(*handwritten, *colmap, /*ordered=*/false));
}

// (a) COLMAP's TXT -> model -> TXT is byte for byte COLMAP's TXT.
TEST_F(ColmapModelTest, TextRoundTripIsByteExact) {
  StatusOr<ColmapModel> model = ReadColmapModelText(kGolden / "txt");
  ASSERT_TRUE(model.ok());
  ASSERT_TRUE(WriteColmapModel(*model, dir_ / "out", ColmapFormat::kText).ok());
  ExpectSameFiles(kGolden / "txt", dir_ / "out", kTextFiles);
}

// (b) COLMAP's BIN -> model -> BIN is byte for byte COLMAP's BIN.
TEST_F(ColmapModelTest, BinaryRoundTripIsByteExact) {
  StatusOr<ColmapModel> model = ReadColmapModelBinary(kGolden / "bin");
  ASSERT_TRUE(model.ok());
  ASSERT_TRUE(WriteColmapModel(*model, dir_ / "out", ColmapFormat::kBinary).ok());
  ExpectSameFiles(kGolden / "bin", dir_ / "out", kBinaryFiles);
}

// (c) COLMAP's TXT -> model -> BIN is COLMAP's BIN of that model, and back.
TEST_F(ColmapModelTest, ConvertingMatchesColmapsConversion) {
  StatusOr<ColmapModel> from_text = ReadColmapModelText(kGolden / "txt");
  ASSERT_TRUE(from_text.ok());
  ASSERT_TRUE(WriteColmapModel(*from_text, dir_ / "bin", ColmapFormat::kBinary).ok());
  ExpectSameFiles(kGolden / "bin", dir_ / "bin", kBinaryFiles);

  StatusOr<ColmapModel> from_binary = ReadColmapModelBinary(kGolden / "bin");
  ASSERT_TRUE(from_binary.ok());
  ASSERT_TRUE(WriteColmapModel(*from_binary, dir_ / "txt", ColmapFormat::kText).ok());
  ExpectSameFiles(kGolden / "txt", dir_ / "txt", kTextFiles);
}

// (d) Our own writes read back to the same model and write the same bytes.
TEST_F(ColmapModelTest, OwnWritesRoundTrip) {
  const ColmapModel model = MakeModel();
  ASSERT_TRUE(model.Validate().ok()) << model.Validate().ToString();
  for (const ColmapFormat format : {ColmapFormat::kText, ColmapFormat::kBinary}) {
    SCOPED_TRACE(format == ColmapFormat::kText ? "TXT" : "BIN");
    const auto& names = format == ColmapFormat::kText ? kTextFiles : kBinaryFiles;
    ASSERT_TRUE(WriteColmapModel(model, dir_ / "first", format).ok());
    StatusOr<ColmapModel> read = ReadColmapModel(dir_ / "first");
    ASSERT_TRUE(read.ok()) << read.status().ToString();
    EXPECT_TRUE(SameModel(model, *read, /*ordered=*/true));
    ASSERT_TRUE(WriteColmapModel(*read, dir_ / "second", format).ok());
    ExpectSameFiles(dir_ / "first", dir_ / "second", names);
    fs::remove_all(dir_ / "first");
    fs::remove_all(dir_ / "second");
  }
}

TEST_F(ColmapModelTest, TextHeaderCarriesCountsAndMeans) {
  ASSERT_TRUE(WriteColmapModel(MakeTinyModel(), dir_, ColmapFormat::kText).ok());
  EXPECT_EQ(ReadBytes(dir_ / "cameras.txt"),
            "# Camera list with one line of data per camera:\n"
            "#   CAMERA_ID, MODEL, WIDTH, HEIGHT, PARAMS[]\n"
            "# Number of cameras: 1\n"
            "1 PINHOLE 640 480 500 500 320 240\n");
  EXPECT_EQ(ReadBytes(dir_ / "images.txt"),
            "# Image list with two lines of data per image:\n"
            "#   IMAGE_ID, QW, QX, QY, QZ, TX, TY, TZ, CAMERA_ID, NAME\n"
            "#   POINTS2D[] as (X, Y, POINT3D_ID)\n"
            "# Number of images: 1, mean observations per image: 1\n"
            "1 1 0 0 0 0 0 0 1 a.jpg\n"
            "10 20 1 30 40 -1\n");
  EXPECT_EQ(ReadBytes(dir_ / "points3D.txt"),
            "# 3D point list with one line of data per point:\n"
            "#   POINT3D_ID, X, Y, Z, R, G, B, ERROR, TRACK[] as (IMAGE_ID, POINT2D_IDX)\n"
            "# Number of points: 1, mean track length: 1\n"
            "1 0 0 5 255 0 0 0.5 1 0\n");
}

TEST_F(ColmapModelTest, EmptyModelRoundTrips) {
  const ColmapModel empty;
  EXPECT_EQ(empty.NumObservations(), 0u);
  EXPECT_EQ(empty.MeanTrackLength(), 0.0);
  EXPECT_EQ(empty.MeanObservationsPerImage(), 0.0);
  EXPECT_EQ(empty.MeanReprojectionError(), 0.0);
  EXPECT_TRUE(empty.Validate().ok());
  for (const ColmapFormat format : {ColmapFormat::kText, ColmapFormat::kBinary}) {
    const fs::path out = dir_ / (format == ColmapFormat::kText ? "txt" : "bin");
    ASSERT_TRUE(WriteColmapModel(empty, out, format).ok());
    StatusOr<ColmapModel> read = ReadColmapModel(out);
    ASSERT_TRUE(read.ok()) << read.status().ToString();
    EXPECT_TRUE(read->cameras.empty());
    EXPECT_TRUE(read->images.empty());
    EXPECT_TRUE(read->points3d.empty());
  }
  EXPECT_THAT(ReadBytes(dir_ / "txt" / "images.txt"),
              HasSubstr("# Number of images: 0, mean observations per image: 0\n"));
  EXPECT_EQ(ReadBytes(dir_ / "bin" / "cameras.bin"), std::string(8, '\0'));
}

// COLMAP itself reads what we write (BIN and TXT) and converts it to the same model.
TEST_F(ColmapModelTest, ColmapReadsOurFiles) {
  if (!fs::exists(kColmap)) {
    GTEST_FAIL() << kColmap << " not found; install the Debian package colmap to run this test";
  }
  const ColmapModel model = MakeModel();
  ASSERT_TRUE(WriteColmapModel(model, dir_ / "ours_bin", ColmapFormat::kBinary).ok());
  ASSERT_TRUE(WriteColmapModel(model, dir_ / "ours_txt", ColmapFormat::kText).ok());
  const std::vector<std::pair<std::string, std::string>> conversions = {
      {"ours_bin", "TXT"}, {"ours_txt", "BIN"}, {"ours_bin", "BIN"}, {"ours_txt", "TXT"}};
  for (const auto& [input, type] : conversions) {
    SCOPED_TRACE(fmt::format("{} -> {}", input, type));
    const fs::path output = dir_ / fmt::format("{}_to_{}", input, type);
    fs::create_directories(output);
    const std::string command = fmt::format(
        "{} model_converter --input_path {} --output_path {} --output_type {} > {} 2>&1", kColmap,
        (dir_ / input).string(), output.string(), type, (dir_ / "log.txt").string());
    ASSERT_EQ(std::system(command.c_str()), 0) << command << "\n" << ReadBytes(dir_ / "log.txt");
    StatusOr<ColmapModel> converted = ReadColmapModel(output);
    ASSERT_TRUE(converted.ok()) << converted.status().ToString();
    // COLMAP renormalises quaternions when it reads them: the last bit may change.
    EXPECT_TRUE(SameModel(model, *converted, /*ordered=*/false, /*rotation_tolerance=*/1e-15));
  }
}

// ---------------------------------------------------------------- folders

TEST_F(ColmapModelTest, PrefersBinaryWhenBothFormatsArePresent) {
  const fs::path both = dir_ / "both";
  ASSERT_TRUE(WriteColmapModel(MakeTinyModel(), both, ColmapFormat::kText).ok());
  ASSERT_TRUE(WriteColmapModel(MakeModel(), both, ColmapFormat::kBinary).ok());
  StatusOr<ColmapModel> read = ReadColmapModel(both);
  ASSERT_TRUE(read.ok());
  EXPECT_EQ(read->cameras.size(), 3u);  // MakeModel's
  fs::remove(both / "points3D.bin");    // incomplete BIN: falls back to TXT
  read = ReadColmapModel(both);
  ASSERT_TRUE(read.ok()) << read.status().ToString();
  EXPECT_EQ(read->cameras.size(), 1u);  // MakeTinyModel's
}

TEST_F(ColmapModelTest, IsColmapModelDir) {
  EXPECT_TRUE(IsColmapModelDir(kGolden / "txt"));
  EXPECT_TRUE(IsColmapModelDir(kGolden / "bin"));
  EXPECT_FALSE(IsColmapModelDir(kGolden));
  EXPECT_FALSE(IsColmapModelDir(dir_ / "absent"));
  EXPECT_FALSE(IsColmapModelDir(kGolden / "txt" / "cameras.txt"));
  const fs::path mixed = WriteBinaryModel("cameras.bin", ReadBytes(kGolden / "bin/cameras.bin"));
  fs::remove(mixed / "images.bin");
  fs::copy_file(kGolden / "txt/images.txt", mixed / "images.txt");
  EXPECT_FALSE(IsColmapModelDir(mixed));  // one format must be complete
}

TEST_F(ColmapModelTest, WritesAtomicallyAndOverwrites) {
  const fs::path out = dir_ / "a" / "b";  // parents are created
  ASSERT_TRUE(WriteColmapModel(MakeModel(), out, ColmapFormat::kBinary).ok());
  ASSERT_TRUE(WriteColmapModel(MakeTinyModel(), out, ColmapFormat::kBinary).ok());
  std::vector<std::string> names;
  for (const auto& entry : fs::directory_iterator(out)) {
    names.push_back(entry.path().filename().string());
  }
  std::sort(names.begin(), names.end());
  EXPECT_EQ(names, kBinaryFiles);  // no temporary files left behind
  StatusOr<ColmapModel> read = ReadColmapModel(out);
  ASSERT_TRUE(read.ok());
  EXPECT_TRUE(SameModel(*read, MakeTinyModel(), /*ordered=*/true));
}

TEST_F(ColmapModelTest, MissingFolder) {
  const StatusOr<ColmapModel> read = ReadColmapModel(dir_ / "absent");
  EXPECT_EQ(read.status().code(), StatusCode::kNotFound);
  EXPECT_THAT(read.status().message(), HasSubstr("absent does not exist"));
  EXPECT_EQ(ReadColmapModelText(dir_ / "absent").status().code(), StatusCode::kNotFound);
  EXPECT_EQ(ReadColmapModelBinary(dir_ / "absent").status().code(), StatusCode::kNotFound);
}

TEST_F(ColmapModelTest, FileInsteadOfFolder) {
  const StatusOr<ColmapModel> read = ReadColmapModel(kGolden / "txt" / "cameras.txt");
  EXPECT_EQ(read.status().code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(read.status().message(), HasSubstr("cameras.txt is a file, not a folder"));
  const Status write =
      WriteColmapModel(MakeTinyModel(), kGolden / "README.md", ColmapFormat::kText);
  EXPECT_EQ(write.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(write.message(), HasSubstr("not a folder"));
}

TEST_F(ColmapModelTest, MissingOneFile) {
  const fs::path text = WriteTextModel(kCamerasText, kImagesText, kPointsText);
  fs::remove(text / "images.txt");
  StatusOr<ColmapModel> read = ReadColmapModelText(text);
  EXPECT_EQ(read.status().code(), StatusCode::kNotFound);
  EXPECT_THAT(read.status().message(), HasSubstr("missing images.txt"));
  read = ReadColmapModel(text);
  EXPECT_EQ(read.status().code(), StatusCode::kNotFound);
  EXPECT_THAT(read.status().message(), HasSubstr("incomplete COLMAP model: missing images.txt"));

  const fs::path binary =
      WriteBinaryModel("cameras.bin", ReadBytes(kGolden / "bin/cameras.bin"), "binary");
  fs::remove(binary / "points3D.bin");
  read = ReadColmapModelBinary(binary);
  EXPECT_EQ(read.status().code(), StatusCode::kNotFound);
  EXPECT_THAT(read.status().message(), HasSubstr("missing points3D.bin"));
  read = ReadColmapModel(binary);
  EXPECT_THAT(read.status().message(), HasSubstr("missing points3D.bin"));

  read = ReadColmapModel(dir_);  // an empty folder
  EXPECT_EQ(read.status().code(), StatusCode::kNotFound);
  EXPECT_THAT(read.status().message(), HasSubstr("holds no COLMAP model"));
}

// ---------------------------------------------------------------- TXT bad input

TEST_F(ColmapModelTest, TextMinimalModelIsValid) {
  StatusOr<ColmapModel> read =
      ReadColmapModel(WriteTextModel(kCamerasText, kImagesText, kPointsText));
  ASSERT_TRUE(read.ok()) << read.status().ToString();
  EXPECT_TRUE(SameModel(*read, MakeTinyModel(), /*ordered=*/true));
}

TEST_F(ColmapModelTest, TextAcceptsCrLfTabsAndEmptyPoints2dLine) {
  const std::string images =
      "# header\r\n1\t1 0 0 0  0 0 0 1 a.jpg\r\n10 20 1 30 40 -1\r\n"
      "2 1 0 0 0 0 0 0 1 b.jpg\r\n\r\n";
  StatusOr<ColmapModel> read = ReadColmapModel(WriteTextModel(kCamerasText, images, kPointsText));
  ASSERT_TRUE(read.ok()) << read.status().ToString();
  ASSERT_EQ(read->images.size(), 2u);
  EXPECT_TRUE(read->FindImage(2)->points2d.empty());
  EXPECT_EQ(read->FindImage(1)->name, "a.jpg");
}

// One malformed TXT model: the files (valid unless replaced), the expected
// code and a substring of the message.
struct BadTextCase {
  std::string name;
  std::string cameras = kCamerasText;
  std::string images = kImagesText;
  std::string points = kPointsText;
  StatusCode code = StatusCode::kDataLoss;
  std::string message;
};

std::string ImageLines(const std::string& pose, const std::string& points2d) {
  return kImagesHeader + pose + "\n" + points2d + "\n";
}
const std::string kPose = "1 1 0 0 0 0 0 0 1 a.jpg";

const BadTextCase kBadTextCases[] = {
    {.name = "WrongNumberOfFields",
     .images = kImagesText + "2 1 0 0 0 0 0 1 b.jpg\n\n",  // no TZ
     .message = "images.txt:7: expected 10 fields (IMAGE_ID QW QX QY QZ TX TY TZ CAMERA_ID NAME), "
                "found 9"},
    {.name = "ImageNameWithSpace",
     .images = ImageLines("1 1 0 0 0 0 0 0 1 my photo.jpg", ""),
     .message = "images.txt:5: expected 10 fields (IMAGE_ID QW QX QY QZ TX TY TZ CAMERA_ID NAME), "
                "found 11 (images.txt cannot hold image names with spaces)"},
    {.name = "CameraParameterCount",
     .cameras = "1 PINHOLE 640 480 500 500 320\n",
     .message = "cameras.txt:1: camera 1: model PINHOLE takes 4 parameters (fx, fy, cx, cy): "
                "expected 8 fields, found 7"},
    {.name = "CameraLineTooShort",
     .cameras = "1 PINHOLE 640\n",
     .message = "cameras.txt:1: expected at least 4 fields"},
    {.name = "UnknownCameraModel",
     .cameras = "# c\n\n1 FISHEYE_FOO 640 480 1 2 3\n",
     .message = "cameras.txt:3: camera 1: unknown camera model 'FISHEYE_FOO'"},
    {.name = "UnsupportedColmapModel",
     .cameras = "1 FULL_OPENCV 640 480 1 2 3 4 5 6 7 8 9 10 11 12\n",
     .message = "FULL_OPENCV is a COLMAP model that scanplan does not support"},
    {.name = "InvalidCameraParameters",
     .cameras = "1 PINHOLE 640 480 0 500 320 240\n",
     .message = "cameras.txt:1: camera PINHOLE: focal length fx = 0 must be > 0"},
    {.name = "NonNumericQuaternion",
     .images = ImageLines("1 1 0 zero 0 0 0 0 1 a.jpg", ""),
     .message = "images.txt:5: QY = 'zero' is not a number"},
    {.name = "NonIntegerWidth",
     .cameras = "1 PINHOLE 640.5 480 500 500 320 240\n",
     .message = "cameras.txt:1: WIDTH = '640.5' is not an integer"},
    {.name = "ColorOutOfRange",
     .points = "1 0 0 5 256 0 0 0.5 1 0\n",
     .message = "points3D.txt:1: R = '256' is not an integer in [0, 255]"},
    {.name = "NonNumericPoint3dId",
     .images = ImageLines(kPose, "10 20 x 30 40 -1"),
     .message = "images.txt:6: POINTS2D line of image 1: point2D 0 POINT3D_ID = 'x'"},
    {.name = "NegativePoint3dId",
     .images = ImageLines(kPose, "10 20 -2 30 40 -1"),
     .message = "point2D 0 POINT3D_ID = '-2' is neither -1 nor"},
    {.name = "NonNumericTrack",
     .points = "1 0 0 5 255 0 0 0.5 1 x\n",
     .message = "points3D.txt:1: track element 0 POINT2D_IDX = 'x'"},
    {.name = "InfinitePoint2d",
     .images = ImageLines(kPose, "10 inf 1 30 40 -1"),
     .message = "images.txt:6: POINTS2D line of image 1: point2D 0 Y = 'inf' is not finite"},
    {.name = "NanPoint3d",
     .points = "1 nan 0 5 255 0 0 0.5 1 0\n",
     .message = "points3D.txt:1: X = 'nan' is not finite"},
    {.name = "OverflowingCoordinate",
     .points = "1 0 0 1e999 255 0 0 0.5 1 0\n",
     .message = "points3D.txt:1: Z = '1e999' is not finite"},
    {.name = "ImageWithoutPoints2dLine",
     .images = kImagesHeader + kPose,
     .message = "images.txt:5: image 1 has no POINTS2D line (the file ends)"},
    {.name = "CommentInsteadOfPoints2dLine",
     .images = ImageLines(kPose, "# oops\n10 20 1"),
     .message = "images.txt:6: expected the POINTS2D line of image 1, found a comment"},
    {.name = "NextImageTakenForPoints2dLine",
     .images = ImageLines(kPose, "2 1 0 0 0 0 0 0 1 b.jpg\n10 20 1"),
     .message = "images.txt:6: POINTS2D line of image 1 has 10 fields"},
    {.name = "PointsWrongFieldCount",
     .points = "\n1 0 0 5 255 0 0 0.5 1\n",
     .message = "points3D.txt:2: expected 8 fields (POINT3D_ID X Y Z R G B ERROR) followed by "
                "IMAGE_ID POINT2D_IDX pairs, found 9"},
    {.name = "DuplicateCamera",
     .cameras = kCamerasText + kCamerasText,
     .message = "cameras.txt:4: duplicate camera id 1"},
    {.name = "DuplicatePoint",
     .points = kPointsText + kPointsText,
     .message = "points3D.txt:2: duplicate point3D id 1"},
    {.name = "InconsistentModel",
     .images = ImageLines("1 1 0 0 0 0 0 0 2 a.jpg", "10 20 1"),
     .code = StatusCode::kInvalidArgument,
     .message = "is inconsistent: image 1 (a.jpg) refers to camera 2, which is not in the model"},
};

class ColmapBadTextTest : public ColmapModelTest,
                          public ::testing::WithParamInterface<BadTextCase> {};

TEST_P(ColmapBadTextTest, FailsWithCodeAndMessage) {
  const BadTextCase& bad = GetParam();
  const StatusOr<ColmapModel> read =
      ReadColmapModel(WriteTextModel(bad.cameras, bad.images, bad.points));
  EXPECT_EQ(read.status().code(), bad.code) << read.status().ToString();
  EXPECT_THAT(read.status().message(), HasSubstr(bad.message));
}

INSTANTIATE_TEST_SUITE_P(Cases, ColmapBadTextTest, ::testing::ValuesIn(kBadTextCases),
                         [](const ::testing::TestParamInfo<BadTextCase>& info) {
                           return info.param.name;
                         });

// Every prefix of every golden TXT file either reads or fails cleanly.
TEST_F(ColmapModelTest, TextTruncationsNeverCrash) {
  for (const std::string& name : kTextFiles) {
    const std::string golden = ReadBytes(kGolden / "txt" / name);
    const fs::path model = dir_ / "model";
    for (const std::string& other : kTextFiles) {
      WriteBytes(model / other, ReadBytes(kGolden / "txt" / other));
    }
    for (size_t size = 0; size < golden.size(); ++size) {
      WriteBytes(model / name, golden.substr(0, size));
      const StatusOr<ColmapModel> read = ReadColmapModelText(model);
      if (!read.ok()) {
        EXPECT_FALSE(read.status().message().empty());
      }
    }
  }
}

// ---------------------------------------------------------------- BIN bad input

// Golden images.bin: record 0 (image 3, "sub/c.png", 4 points2D) is bytes
// [8, 186), record 1 (image 2) [186, 336), record 2 (image 1) [336, 486).
TEST_F(ColmapModelTest, BinaryTruncatedFile) {
  const std::string golden = ReadBytes(kGolden / "bin/images.bin");
  ASSERT_EQ(golden.size(), 486u);
  const StatusOr<ColmapModel> read =
      ReadColmapModel(WriteBinaryModel("images.bin", golden.substr(0, 200)));
  EXPECT_EQ(read.status().code(), StatusCode::kDataLoss);
  // image_id at 186, qw at 190, qx at 198..206 > 200.
  EXPECT_THAT(read.status().message(),
              HasSubstr("images.bin: image 2 (record 1 of 3, starting at byte 186): truncated: "
                        "needs 8 bytes for qx at byte 198, but the file has 200 bytes"));

  const StatusOr<ColmapModel> header =
      ReadColmapModel(WriteBinaryModel("cameras.bin", std::string(3, '\0'), "header"));
  EXPECT_THAT(header.status().message(),
              HasSubstr("cameras.bin: truncated: needs 8 bytes for the number of camera records"));

  // Cut inside the name "sub/c.png" of record 0 (it starts at byte 8 + 64).
  const StatusOr<ColmapModel> name =
      ReadColmapModel(WriteBinaryModel("images.bin", golden.substr(0, 75), "name"));
  EXPECT_THAT(name.status().message(),
              HasSubstr("the name starting at byte 72 has no terminating"));
}

TEST_F(ColmapModelTest, BinaryAbsurdCounts) {
  std::string images = ReadBytes(kGolden / "bin/images.bin");
  Patch<uint64_t>(&images, 82, uint64_t{1} << 40);  // num_points2D of record 0
  StatusOr<ColmapModel> read = ReadColmapModel(WriteBinaryModel("images.bin", images));
  EXPECT_EQ(read.status().code(), StatusCode::kDataLoss);
  EXPECT_THAT(read.status().message(),
              HasSubstr("images.bin: image 3 (record 0 of 3, starting at byte 8): num_points2D = "
                        "1099511627776 needs at least 24 bytes each, but only 396 bytes remain"));

  std::string cameras = ReadBytes(kGolden / "bin/cameras.bin");
  Patch<uint64_t>(&cameras, 0, ~uint64_t{0});  // reads the 2 cameras there, then stops
  read = ReadColmapModel(WriteBinaryModel("cameras.bin", cameras, "cameras"));
  EXPECT_THAT(read.status().message(),
              HasSubstr("cameras.bin: camera (record 2 of 18446744073709551615, starting at "
                        "byte 120): truncated: needs 4 bytes for camera_id at byte 120"));

  std::string points = ReadBytes(kGolden / "bin/points3D.bin");
  Patch<uint64_t>(&points, 8 + 8 + 24 + 3 + 8, uint64_t{1} << 61);  // track_length of record 0
  read = ReadColmapModel(WriteBinaryModel("points3D.bin", points, "points"));
  EXPECT_THAT(read.status().message(),
              HasSubstr("points3D.bin: point3D 4 (record 0 of 4, starting at byte 8): "
                        "track_length = 2305843009213693952"));
}

TEST_F(ColmapModelTest, BinaryUnknownModelId) {
  std::string cameras = ReadBytes(kGolden / "bin/cameras.bin");
  Patch<int32_t>(&cameras, 12, 99);  // model_id of record 0 (camera 2)
  StatusOr<ColmapModel> read = ReadColmapModel(WriteBinaryModel("cameras.bin", cameras));
  EXPECT_EQ(read.status().code(), StatusCode::kDataLoss);
  EXPECT_THAT(read.status().message(),
              HasSubstr("cameras.bin: camera 2 (record 0 of 2, starting at byte 8): unknown "
                        "camera model id 99"));
  Patch<int32_t>(&cameras, 12, -5);
  read = ReadColmapModel(WriteBinaryModel("cameras.bin", cameras, "negative"));
  EXPECT_THAT(read.status().message(), HasSubstr("unknown camera model id -5"));
  Patch<int32_t>(&cameras, 12, 6);
  read = ReadColmapModel(WriteBinaryModel("cameras.bin", cameras, "full_opencv"));
  EXPECT_THAT(read.status().message(), HasSubstr("camera model id 6 (FULL_OPENCV) is a COLMAP"));
}

TEST_F(ColmapModelTest, BinaryHugeImageSize) {
  std::string cameras = ReadBytes(kGolden / "bin/cameras.bin");
  Patch<uint64_t>(&cameras, 16, uint64_t{1} << 40);  // width of record 0
  const StatusOr<ColmapModel> read = ReadColmapModel(WriteBinaryModel("cameras.bin", cameras));
  EXPECT_EQ(read.status().code(), StatusCode::kDataLoss);
  EXPECT_THAT(read.status().message(), HasSubstr("image size 1099511627776x600"));
}

TEST_F(ColmapModelTest, BinaryTrailingBytes) {
  const StatusOr<ColmapModel> read = ReadColmapModel(
      WriteBinaryModel("points3D.bin", ReadBytes(kGolden / "bin/points3D.bin") + "xyz"));
  EXPECT_EQ(read.status().code(), StatusCode::kDataLoss);
  EXPECT_THAT(read.status().message(),
              HasSubstr("points3D.bin: 3 bytes after the last record (which ends at byte 268)"));
}

TEST_F(ColmapModelTest, BinaryDuplicateId) {
  std::string images = ReadBytes(kGolden / "bin/images.bin");
  Patch<uint32_t>(&images, 186, 3);  // record 1 takes image 3's id
  const StatusOr<ColmapModel> read = ReadColmapModel(WriteBinaryModel("images.bin", images));
  EXPECT_EQ(read.status().code(), StatusCode::kDataLoss);
  EXPECT_THAT(read.status().message(), HasSubstr("record 1 of 3, starting at byte 186): "
                                                 "duplicate image id 3"));
}

// Every prefix of every golden BIN file fails cleanly, naming the file;
// every single-byte corruption reads or fails cleanly.
TEST_F(ColmapModelTest, BinaryCorruptionsNeverCrash) {
  for (const std::string& name : kBinaryFiles) {
    SCOPED_TRACE(name);
    const std::string golden = ReadBytes(kGolden / "bin" / name);
    const fs::path model = WriteBinaryModel(name, golden, name);
    for (size_t size = 0; size < golden.size(); ++size) {
      WriteBytes(model / name, golden.substr(0, size));
      const StatusOr<ColmapModel> read = ReadColmapModelBinary(model);
      ASSERT_EQ(read.status().code(), StatusCode::kDataLoss) << size;
      ASSERT_THAT(read.status().message(), HasSubstr(name)) << size;
    }
    for (size_t offset = 0; offset < golden.size(); ++offset) {
      for (const char value : {'\xff', '\x7f', '\0'}) {
        std::string corrupt = golden;
        corrupt[offset] = value;
        WriteBytes(model / name, corrupt);
        const StatusOr<ColmapModel> read = ReadColmapModelBinary(model);
        if (!read.ok()) {
          ASSERT_FALSE(read.status().message().empty());
        }
      }
    }
  }
}

// ---------------------------------------------------------------- Validate

TEST_F(ColmapModelTest, ValidateImageWithMissingCamera) {
  ColmapModel model = MakeTinyModel();
  model.FindImage(1)->camera_id = 2;
  const Status status = model.Validate();
  EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(status.message(),
              HasSubstr("image 1 (a.jpg) refers to camera 2, which is not in the model"));
}

TEST_F(ColmapModelTest, ValidateTrackWithMissingImage) {
  ColmapModel model = MakeTinyModel();
  ASSERT_TRUE(model.AddPoint3d({.point3d_id = 2, .track = {{9, 0}}}).ok());
  const Status status = model.Validate();
  EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(status.message(),
              HasSubstr("point3D 2: track element 0 refers to image 9, which is not in the model"));
}

TEST_F(ColmapModelTest, ValidateTrackErrors) {
  {
    ColmapModel model = MakeTinyModel();
    model.FindPoint3d(1)->track.push_back({1, 5});
    EXPECT_THAT(model.Validate().message(),
                HasSubstr("point3D 1: track element 1 refers to point2D 5 of image 1, which has "
                          "only 2 points2D"));
  }
  {
    ColmapModel model = MakeTinyModel();
    model.FindPoint3d(1)->track.push_back({1, 1});  // point2D 1 has no point3D
    EXPECT_THAT(model.Validate().message(),
                HasSubstr("refers to point2D 1 of image 1, which observes no point3D (-1)"));
  }
  {
    ColmapModel model = MakeTinyModel();
    model.FindPoint3d(1)->track.push_back({1, 0});
    EXPECT_THAT(model.Validate().message(),
                HasSubstr("point3D 1: track lists point2D 0 of image 1 more than once"));
  }
  {
    ColmapModel model = MakeTinyModel();
    model.FindImage(1)->points2d[1].point3d_id = 1;  // not in point 1's track
    EXPECT_THAT(model.Validate().message(),
                HasSubstr("image 1 (a.jpg): point2D 1 refers to point3D 1, whose track does not "
                          "list it"));
  }
  {
    ColmapModel model = MakeTinyModel();
    model.FindImage(1)->points2d[1].point3d_id = 8;
    EXPECT_THAT(model.Validate().message(),
                HasSubstr("point2D 1 refers to point3D 8, which is not in the model"));
  }
}

TEST_F(ColmapModelTest, ValidateValues) {
  {
    ColmapModel model = MakeTinyModel();
    model.FindImage(1)->cam_from_world.rotation.coeffs() *= 2.0;
    EXPECT_THAT(model.Validate().message(), HasSubstr("has norm 2, not 1"));
  }
  {
    ColmapModel model = MakeTinyModel();
    model.FindImage(1)->cam_from_world.translation.x() = NAN;
    EXPECT_THAT(model.Validate().message(), HasSubstr("image 1 (a.jpg): pose is not finite"));
  }
  {
    ColmapModel model = MakeTinyModel();
    model.FindImage(1)->points2d[0].xy.y() = INFINITY;
    EXPECT_THAT(model.Validate().message(), HasSubstr("point2D 0 (10, inf) is not finite"));
  }
  {
    ColmapModel model = MakeTinyModel();
    model.FindPoint3d(1)->error = NAN;
    EXPECT_THAT(model.Validate().message(), HasSubstr("point3D 1: position"));
  }
  {
    ColmapModel model = MakeTinyModel();
    model.FindCamera(1)->params[0] = -1;
    const Status status = model.Validate();
    EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
    EXPECT_THAT(status.message(), HasSubstr("camera 1: "));
  }
  {
    ColmapModel model = MakeTinyModel();
    model.FindImage(1)->image_id = 4;
    EXPECT_THAT(model.Validate().message(),
                HasSubstr("image stored under id 1 says its image_id is 4"));
  }
  {
    ColmapModel model;
    ASSERT_TRUE(model.AddPoint3d({.point3d_id = kInvalidPoint3dId}).ok());
    EXPECT_THAT(model.Validate().message(), HasSubstr("is the invalid id"));
  }
}

TEST_F(ColmapModelTest, AddRejectsDuplicatesAndBadTracks) {
  ColmapModel model = MakeTinyModel();
  EXPECT_THAT(model.AddCamera(1, model.cameras.at(0).second).message(),
              HasSubstr("camera id 1 is already in the model"));
  EXPECT_EQ(model.AddImage({.image_id = 1}).code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(model.AddPoint3d({.point3d_id = 1}).message(),
              HasSubstr("point3D id 1 is already in the model"));
  EXPECT_EQ(model.cameras.size(), 1u);
  EXPECT_EQ(model.images.size(), 1u);

  EXPECT_THAT(model.AddPoint3dWithTrack({.point3d_id = 2, .track = {{1, 1}, {5, 0}}}).message(),
              HasSubstr("names image 5, which is not in the model"));
  EXPECT_THAT(model.AddPoint3dWithTrack({.point3d_id = 2, .track = {{1, 2}}}).message(),
              HasSubstr("names point2D 2 of image 1, which has 2"));
  EXPECT_THAT(model.AddPoint3dWithTrack({.point3d_id = 2, .track = {{1, 0}}}).message(),
              HasSubstr("point2D 0 of image 1 already observes point3D 1"));
  EXPECT_THAT(model.AddPoint3dWithTrack({.point3d_id = 2, .track = {{1, 1}, {1, 1}}}).message(),
              HasSubstr("more than once"));
  // Failed adds changed nothing.
  EXPECT_EQ(model.points3d.size(), 1u);
  EXPECT_FALSE(model.FindImage(1)->points2d[1].HasPoint3d());
  EXPECT_TRUE(model.Validate().ok());
}

// ---------------------------------------------------------------- write errors

TEST_F(ColmapModelTest, WriteRejectsNamesTextCannotHold) {
  ColmapModel model = MakeTinyModel();
  model.FindImage(1)->name = "my photo.jpg";
  const Status status = WriteColmapModel(model, dir_ / "out", ColmapFormat::kText);
  EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(status.message(), HasSubstr("image 1: name 'my photo.jpg' cannot be stored"));
  EXPECT_FALSE(fs::exists(dir_ / "out" / "images.txt"));
  // BIN holds it, and it reads back.
  ASSERT_TRUE(WriteColmapModel(model, dir_ / "bin", ColmapFormat::kBinary).ok());
  StatusOr<ColmapModel> read = ReadColmapModel(dir_ / "bin");
  ASSERT_TRUE(read.ok());
  EXPECT_EQ(read->FindImage(1)->name, "my photo.jpg");

  model.FindImage(1)->name = std::string("a\0b", 3);
  EXPECT_THAT(WriteColmapModel(model, dir_ / "nul", ColmapFormat::kBinary).message(),
              HasSubstr("NUL"));
}

TEST_F(ColmapModelTest, WriteRejectsInconsistentModel) {
  ColmapModel model = MakeTinyModel();
  model.FindImage(1)->camera_id = 2;
  const Status status = WriteColmapModel(model, dir_ / "out", ColmapFormat::kBinary);
  EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(status.message(), HasSubstr("inconsistent COLMAP model: image 1 (a.jpg)"));
  EXPECT_FALSE(fs::exists(dir_ / "out"));
}

TEST_F(ColmapModelTest, RecordsIterateInInsertionOrder) {
  const ColmapModel model = MakeModel();
  std::vector<uint32_t> camera_ids;
  for (const auto& [id, camera] : model.cameras) camera_ids.push_back(id);
  EXPECT_EQ(camera_ids, (std::vector<uint32_t>{7, 3, 5}));
  std::vector<uint64_t> point_ids;
  for (const auto& [id, point] : model.points3d) point_ids.push_back(point.point3d_id);
  EXPECT_EQ(point_ids, (std::vector<uint64_t>{100, 7, 55}));
  EXPECT_EQ(model.images.IndexOf(30), 2u);
  EXPECT_EQ(model.images.IndexOf(31), ColmapImages::kNotFound);
  // 3 observations: point 100 twice, point 7 once.
  EXPECT_EQ(model.NumObservations(), 3u);
  EXPECT_DOUBLE_EQ(model.MeanTrackLength(), 1.0);
  EXPECT_DOUBLE_EQ(model.MeanObservationsPerImage(), 1.0);
  EXPECT_DOUBLE_EQ(model.MeanReprojectionError(), (0.5 + 1.0 / 3.0 - 1.0) / 3.0);
}

TEST(ModelPointPositionsTest, KeepsThePointsSeenOftenEnoughInTheModelsOrder) {
  // Points seen by 3, 2 and 5 photos: all three, or those seen 3+ times.
  ColmapModel model;
  const std::vector<std::pair<Eigen::Vector3d, int>> points = {
      {{5, 5, 15}, 3}, {{5, 5, 25}, 2}, {{31, 5, 8}, 5}};
  uint64_t id = 7;
  for (const auto& [xyz, views] : points) {
    ColmapPoint3d point{.point3d_id = id++, .xyz = xyz};
    for (int k = 0; k < views; ++k)
      point.track.push_back({.image_id = static_cast<uint32_t>(k + 1)});
    ASSERT_TRUE(model.AddPoint3d(point).ok());
  }
  EXPECT_EQ(ModelPointPositions(model).size(), 3u);
  const std::vector<Eigen::Vector3d> often = ModelPointPositions(model, 3);
  ASSERT_EQ(often.size(), 2u);
  EXPECT_EQ(often[0], Eigen::Vector3d(5, 5, 15));
  EXPECT_EQ(often[1], Eigen::Vector3d(31, 5, 8));
}

}  // namespace
}  // namespace scanplan
