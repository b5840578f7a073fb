#include "scanplan/io/exif.h"

#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <exiv2/exiv2.hpp>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "scanplan/io/image_io.h"

namespace scanplan {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

class ExifTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() /
           fmt::format("scanplan_exif_{}_{}", info->name(), static_cast<int>(getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  // A small JPEG without any metadata.
  fs::path PlainJpeg(const std::string& name) {
    const fs::path path = dir_ / name;
    EXPECT_TRUE(WriteImage(Image(32, 16, 3, 90), path).ok());
    return path;
  }

  fs::path dir_;
};

// Tags as a DJI drone writes them, south-west of Greenwich-and-equator
// values to check the signs: 33 deg 30' 36" S = -33.51, 151 deg 12' 18" W =
// -151.205, altitude 123.456 m below the reference (ref 1) = -123.456.
fs::path WriteTaggedJpeg(const fs::path& path) {
  auto image = Exiv2::ImageFactory::open(path.string());
  image->readMetadata();
  Exiv2::ExifData exif;
  exif["Exif.Image.Make"] = "Acme  ";
  exif["Exif.Image.Model"] = "X1";
  exif["Exif.Photo.DateTimeOriginal"] = "2020:01:02 03:04:05";
  exif["Exif.Photo.FocalLength"] = "361/100";
  exif["Exif.Photo.FocalLengthIn35mmFilm"] = "20";
  exif["Exif.Photo.PixelXDimension"] = "4000";
  exif["Exif.Photo.PixelYDimension"] = "2250";
  exif["Exif.GPSInfo.GPSLatitudeRef"] = "S";
  exif["Exif.GPSInfo.GPSLatitude"] = "33/1 30/1 36/1";
  exif["Exif.GPSInfo.GPSLongitudeRef"] = "W";
  exif["Exif.GPSInfo.GPSLongitude"] = "151/1 12/1 18/1";
  exif["Exif.GPSInfo.GPSAltitudeRef"] = "1";
  exif["Exif.GPSInfo.GPSAltitude"] = "123456/1000";
  Exiv2::XmpProperties::registerNs("http://www.dji.com/drone-dji/1.0/", "drone-dji");
  Exiv2::XmpData xmp;
  xmp["Xmp.drone-dji.GimbalPitchDegree"] = "-89.90";
  xmp["Xmp.drone-dji.GimbalYawDegree"] = "+45.00";
  xmp["Xmp.drone-dji.GimbalRollDegree"] = "+0.50";
  xmp["Xmp.drone-dji.FlightPitchDegree"] = "+1.80";
  xmp["Xmp.drone-dji.FlightYawDegree"] = "-138.70";
  xmp["Xmp.drone-dji.FlightRollDegree"] = "+3.00";
  xmp["Xmp.drone-dji.RelativeAltitude"] = "+39.80";
  xmp["Xmp.drone-dji.AbsoluteAltitude"] = "+198.31";
  image->setExifData(exif);
  image->setXmpData(xmp);
  image->writeMetadata();
  return path;
}

TEST_F(ExifTest, ReadsEveryField) {
  const fs::path path = WriteTaggedJpeg(PlainJpeg("tagged.jpg"));
  StatusOr<ExifData> exif = ReadExif(path);
  ASSERT_TRUE(exif.ok()) << exif.status().ToString();
  EXPECT_EQ(exif->make, "Acme");
  EXPECT_EQ(exif->model, "X1");
  EXPECT_EQ(exif->datetime_original, "2020:01:02 03:04:05");
  EXPECT_EQ(exif->width_px, 4000);
  EXPECT_EQ(exif->height_px, 2250);
  EXPECT_DOUBLE_EQ(exif->focal_length_mm.value(), 3.61);
  EXPECT_DOUBLE_EQ(exif->focal_length_35mm_mm.value(), 20.0);
  ASSERT_TRUE(exif->has_gps());
  EXPECT_NEAR(*exif->latitude_deg, -33.51, 1e-12);
  EXPECT_NEAR(*exif->longitude_deg, -151.205, 1e-12);
  EXPECT_NEAR(exif->altitude_m.value(), -123.456, 1e-12);
  EXPECT_DOUBLE_EQ(exif->gimbal_pitch_deg.value(), -89.9);
  EXPECT_DOUBLE_EQ(exif->gimbal_yaw_deg.value(), 45.0);
  EXPECT_DOUBLE_EQ(exif->gimbal_roll_deg.value(), 0.5);
  EXPECT_DOUBLE_EQ(exif->flight_pitch_deg.value(), 1.8);
  EXPECT_DOUBLE_EQ(exif->flight_yaw_deg.value(), -138.7);
  EXPECT_DOUBLE_EQ(exif->flight_roll_deg.value(), 3.0);
  EXPECT_DOUBLE_EQ(exif->relative_altitude_m.value(), 39.8);
  EXPECT_DOUBLE_EQ(exif->absolute_altitude_m.value(), 198.31);
}

TEST_F(ExifTest, SizeFallsBackToTheImage) {
  const fs::path path = PlainJpeg("nosize.jpg");
  auto image = Exiv2::ImageFactory::open(path.string());
  image->readMetadata();
  Exiv2::ExifData exif;
  exif["Exif.Image.Make"] = "Acme";
  image->setExifData(exif);
  image->writeMetadata();
  StatusOr<ExifData> data = ReadExif(path);
  ASSERT_TRUE(data.ok()) << data.status().ToString();
  EXPECT_EQ(data->width_px, 32);
  EXPECT_EQ(data->height_px, 16);
  EXPECT_FALSE(data->has_gps());
  EXPECT_FALSE(data->focal_length_mm.has_value());
  EXPECT_FALSE(data->gimbal_pitch_deg.has_value());
}

TEST_F(ExifTest, NoExifIsInvalidArgument) {
  StatusOr<ExifData> exif = ReadExif(PlainJpeg("plain.jpg"));
  EXPECT_EQ(exif.status().code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(exif.status().message(), HasSubstr("plain.jpg: has no EXIF data"));
}

TEST_F(ExifTest, MissingFileIsNotFound) {
  StatusOr<ExifData> exif = ReadExif(dir_ / "gone.jpg");
  EXPECT_EQ(exif.status().code(), StatusCode::kNotFound);
  EXPECT_THAT(exif.status().message(), HasSubstr("gone.jpg: no such file"));
}

TEST_F(ExifTest, FolderIsInvalidArgument) {
  fs::create_directory(dir_ / "d.jpg");
  StatusOr<ExifData> exif = ReadExif(dir_ / "d.jpg");
  EXPECT_EQ(exif.status().code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(exif.status().message(), HasSubstr("d.jpg: is a folder"));
}

TEST_F(ExifTest, CorruptJpegIsDataLoss) {
  const fs::path path = dir_ / "corrupt.jpg";
  std::ofstream(path, std::ios::binary) << std::string("\xFF\xD8\xFF\xE1\x00\x10garbage!", 14);
  StatusOr<ExifData> exif = ReadExif(path);
  EXPECT_EQ(exif.status().code(), StatusCode::kDataLoss) << exif.status().ToString();
  EXPECT_THAT(exif.status().message(), HasSubstr("corrupt.jpg: cannot read metadata"));

  const fs::path text = dir_ / "text.jpg";
  std::ofstream(text) << "not an image at all";
  EXPECT_EQ(ReadExif(text).status().code(), StatusCode::kDataLoss);
}

// One row of exif_summary.csv (exiftool's output): column name -> text.
std::vector<std::map<std::string, std::string>> ReadCsv(const fs::path& path) {
  std::ifstream in(path);
  std::vector<std::map<std::string, std::string>> rows;
  std::string line;
  std::vector<std::string> header;
  auto split = [](const std::string& text) {
    std::vector<std::string> cells;
    std::stringstream stream(text);
    std::string cell;
    while (std::getline(stream, cell, ',')) cells.push_back(cell);
    return cells;
  };
  while (std::getline(in, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    if (header.empty()) {
      header = split(line);
      continue;
    }
    const std::vector<std::string> cells = split(line);
    std::map<std::string, std::string> row;
    for (size_t i = 0; i < header.size() && i < cells.size(); ++i) row[header[i]] = cells[i];
    rows.push_back(row);
  }
  return rows;
}

TEST(ExifRealDataTest, BrightonPhotosMatchExifSummary) {
  const fs::path dir = fs::path(SCANPLAN_SHARED_DATA_DIR) / "drone/brighton_beach";
  if (!fs::exists(dir / "exif_summary.csv")) GTEST_FAIL() << "real data not found: " << dir;
  const auto rows = ReadCsv(dir / "exif_summary.csv");
  ASSERT_EQ(rows.size(), 18u);
  // Every column the CSV has, with the tolerance its printed precision allows.
  const std::vector<std::string> expected_columns = {
      "SourceFile",        "FileName",          "Model",
      "ImageWidth",        "ImageHeight",       "FocalLength",
      "DateTimeOriginal",  "GPSLatitude",       "GPSLongitude",
      "GPSAltitude",       "RelativeAltitude",  "AbsoluteAltitude",
      "GimbalPitchDegree", "GimbalYawDegree",   "GimbalRollDegree",
      "FlightYawDegree",   "FlightPitchDegree", "FlightRollDegree"};
  for (const std::string& column : expected_columns) ASSERT_TRUE(rows[0].count(column)) << column;
  ASSERT_EQ(rows[0].size(), expected_columns.size()) << "a new column needs a check here";
  auto number = [](const std::string& text) { return std::stod(text); };
  for (const auto& row : rows) {
    const fs::path file = dir / row.at("SourceFile");
    SCOPED_TRACE(file.string());
    EXPECT_EQ(file.filename().string(), row.at("FileName"));
    StatusOr<ExifData> exif = ReadExif(file);
    ASSERT_TRUE(exif.ok()) << exif.status().ToString();
    EXPECT_EQ(exif->make, "DJI");
    EXPECT_EQ(exif->model, row.at("Model"));
    EXPECT_EQ(exif->width_px, std::stoi(row.at("ImageWidth")));
    EXPECT_EQ(exif->height_px, std::stoi(row.at("ImageHeight")));
    EXPECT_NEAR(exif->focal_length_mm.value(), number(row.at("FocalLength")), 1e-9);
    EXPECT_EQ(exif->datetime_original, row.at("DateTimeOriginal"));
    EXPECT_NEAR(exif->latitude_deg.value(), number(row.at("GPSLatitude")), 1e-7);
    EXPECT_NEAR(exif->longitude_deg.value(), number(row.at("GPSLongitude")), 1e-7);
    EXPECT_NEAR(exif->altitude_m.value(), number(row.at("GPSAltitude")), 1e-3);
    EXPECT_NEAR(exif->relative_altitude_m.value(), number(row.at("RelativeAltitude")), 1e-9);
    EXPECT_NEAR(exif->absolute_altitude_m.value(), number(row.at("AbsoluteAltitude")), 1e-9);
    EXPECT_NEAR(exif->gimbal_pitch_deg.value(), number(row.at("GimbalPitchDegree")), 1e-9);
    EXPECT_NEAR(exif->gimbal_yaw_deg.value(), number(row.at("GimbalYawDegree")), 1e-9);
    EXPECT_NEAR(exif->gimbal_roll_deg.value(), number(row.at("GimbalRollDegree")), 1e-9);
    EXPECT_NEAR(exif->flight_yaw_deg.value(), number(row.at("FlightYawDegree")), 1e-9);
    EXPECT_NEAR(exif->flight_pitch_deg.value(), number(row.at("FlightPitchDegree")), 1e-9);
    EXPECT_NEAR(exif->flight_roll_deg.value(), number(row.at("FlightRollDegree")), 1e-9);
    EXPECT_DOUBLE_EQ(exif->focal_length_35mm_mm.value(), 20.0);  // not in the CSV; EXIF says 20
  }
}

TEST(GpsAltitudeReferenceTest, ByTheMakersDocumentationOrAMeasuredFlight) {
  EXPECT_EQ(GpsAltitudeReferenceOf({.make = "DJI", .model = "FC300S"}),
            HeightReference::kEllipsoid);  // Phantom 3, Brighton Beach
  EXPECT_EQ(GpsAltitudeReferenceOf({.make = "DJI", .model = "FC3170"}),
            HeightReference::kEgm96);  // DJI documents AMSL
  EXPECT_FALSE(GpsAltitudeReferenceOf({.make = "Canon", .model = "EOS R5"}).has_value());
  EXPECT_FALSE(GpsAltitudeReferenceOf({}).has_value());
  for (const HeightReference r : {HeightReference::kEllipsoid, HeightReference::kEgm96}) {
    EXPECT_EQ(ParseHeightReference(HeightReferenceName(r)).value(), r);
  }
  EXPECT_THAT(ParseHeightReference("amsl").status().message(), HasSubstr("\"egm96\""));
}

}  // namespace
}  // namespace scanplan
