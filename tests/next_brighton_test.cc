// `scanplan next` on a real flight (issue 24): 16 of the 18 Brighton Beach
// photos of a DJI Phantom 3 (../shared/data/drone/brighton_beach), then all
// 18 after "the next flight". The mission reaches all six export formats;
// the QGroundControl plan's home is the take-off point (the first photo's
// GPS position, at its ellipsoidal height minus RelativeAltitude, as
// AMSL through EGM96); the rerun extracts and matches only the two new
// photos. Slow (COLMAP twice, 2-4 minutes on 2 cores); CTest label "slow".

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <exiv2/exiv2.hpp>
#include <filesystem>
#include <functional>
#include <iterator>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cli_runner.h"
#include "scanplan/geometry/geodesy.h"
#include "scanplan/io/exif.h"

namespace scanplan {
namespace {

namespace fs = std::filesystem;
using ::scanplan::testing::CliResult;
using ::scanplan::testing::ReadWholeFile;
using ::scanplan::testing::RunCli;
using ::testing::HasSubstr;

const fs::path kData = fs::path(SCANPLAN_SHARED_DATA_DIR) / "drone" / "brighton_beach";

TEST(NextBrightonTest, RealPhotosToMissionsInEveryFormatThenOnlyNewPhotosMatched) {
  ASSERT_TRUE(fs::exists(kData / "images"))
      << "real data absent: " << kData << " (see ../shared/data/README.md)";
  const fs::path dir =
      fs::temp_directory_path() / ("scanplan_next_brighton_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir / "photos");
  std::vector<fs::path> photos;
  for (const auto& entry : fs::directory_iterator(kData / "images")) photos.push_back(entry.path());
  std::sort(photos.begin(), photos.end());
  ASSERT_EQ(photos.size(), 18u);
  for (int i = 0; i < 16; ++i) fs::copy_file(photos[i], dir / "photos" / photos[i].filename());
  const std::string command = "next --photos " + (dir / "photos").string() + " --out " +
                              (dir / "out").string() + " --max-image-size 1000 --gsd 0.01";
  const CliResult run = RunCli(command);
  ASSERT_EQ(run.exit_code, 0) << run.err;
  std::printf("%s", run.out.c_str());
  const nlohmann::json report = nlohmann::json::parse(ReadWholeFile(dir / "out" / "next.json"));
  EXPECT_EQ(report["photos"], 16);
  EXPECT_EQ(report["new_photos"], 16);
  EXPECT_GT(report["photos_planned"].get<int>(), 0);
  EXPECT_GE(report["flights"].get<int>(), 1);
  // Every format: one file per flight or one for the mission, each read
  // by the exporters' own tests with third-party parsers.
  std::vector<std::string> files;
  for (const auto& entry : fs::directory_iterator(dir / "out" / "export")) {
    files.push_back(entry.path().filename().string());
  }
  for (const char* extension : {".plan", ".waypoints", ".kml", ".geojson", ".csv", ".kmz"}) {
    EXPECT_TRUE(std::any_of(files.begin(), files.end(), [&](const std::string& f) {
      return f.ends_with(extension);
    })) << extension;
  }
  // The plan's home: the first photo (DJI_0018, the earliest) at its
  // take-off height. The Phantom 3 writes ellipsoidal heights (io/exif.h).
  StatusOr<ExifData> first = ReadExif(photos[0]);
  ASSERT_TRUE(first.ok()) << first.status().ToString();
  ASSERT_TRUE(first->relative_altitude_m.has_value());
  const fs::path plan =
      dir / "out" / "export" /
      (fs::exists(dir / "out" / "export" / "next.plan") ? "next.plan" : "next-01.plan");
  const nlohmann::json qgc = nlohmann::json::parse(ReadWholeFile(plan));
  const nlohmann::json& home = qgc["mission"]["plannedHomePosition"];
  const EnuFrame frame = EnuFrame::Create({.latitude_deg = *first->latitude_deg,
                                           .longitude_deg = *first->longitude_deg,
                                           .height_m = 0.0})
                             .value();
  const Eigen::Vector3d offset = frame.EnuFromGeodetic({.latitude_deg = home[0].get<double>(),
                                                        .longitude_deg = home[1].get<double>(),
                                                        .height_m = 0});
  EXPECT_LT(offset.head<2>().norm(), 5.0) << "home within 5 m of the first photo's GPS position";
  const double takeoff_ellipsoidal = *first->altitude_m - *first->relative_altitude_m;
  const double amsl =
      AmslFromEllipsoidalM(*first->latitude_deg, *first->longitude_deg, takeoff_ellipsoidal)
          .value();
  // 198.3 - 39.8 = 158.5 m ellipsoidal, + 28.7 m of geoid: about 187 m AMSL
  // on the shore of Lake Superior (183 m).
  EXPECT_NEAR(home[2].get<double>(), amsl, 0.05);
  EXPECT_NEAR(amsl, 187.2, 1.0);

  // The next flight's photos: the two others. Only they are extracted, and
  // every pair matched now holds one of them (2 x 16 + 1 pairs at most).
  for (int i = 16; i < 18; ++i) fs::copy_file(photos[i], dir / "photos" / photos[i].filename());
  const CliResult again = RunCli(command);
  ASSERT_EQ(again.exit_code, 0) << again.err;
  const nlohmann::json recon =
      nlohmann::json::parse(ReadWholeFile(dir / "out" / "recon" / "report.json"));
  EXPECT_EQ(recon["images"]["total"], 18);
  EXPECT_EQ(recon["images"]["new"], 2);
  EXPECT_LE(recon["pairs"]["matched_now"].get<int>(), 2 * 16 + 1);
  EXPECT_GT(recon["pairs"]["matched_now"].get<int>(), 0);
  fs::remove_all(dir);
}

TEST(NextBadInputTest, NamedWithExitOne) {
  const fs::path dir =
      fs::temp_directory_path() / ("scanplan_next_bad_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir / "one");
  if (fs::exists(kData / "images" / "DJI_0018.JPG")) {
    fs::copy_file(kData / "images" / "DJI_0018.JPG", dir / "one" / "DJI_0018.JPG");
  }
  const CliResult one =
      RunCli("next --photos " + (dir / "one").string() + " --out " + (dir / "out").string());
  EXPECT_EQ(one.exit_code, 1);
  EXPECT_THAT(one.err, HasSubstr("holds 1 photo; a model needs at least two"));
  const CliResult home = RunCli("next --photos " + (dir / "one").string() + " --out " +
                                (dir / "out").string() + " --home 95,10");
  EXPECT_EQ(home.exit_code, 1);
  EXPECT_THAT(home.err, HasSubstr("--home 95,10"));
  const CliResult format = RunCli("next --photos " + (dir / "one").string() + " --out " +
                                  (dir / "out").string() + " --format plan,mavlink");
  EXPECT_EQ(format.exit_code, 1);
  EXPECT_THAT(format.err, HasSubstr("--format"));
  // Two photos, the second's EXIF edited: another camera model, then no GPS.
  fs::create_directories(dir / "two");
  fs::copy_file(kData / "images" / "DJI_0018.JPG", dir / "two" / "DJI_0018.JPG");
  fs::copy_file(kData / "images" / "DJI_0019.JPG", dir / "two" / "DJI_0019.JPG");
  auto edit = [&](const std::function<void(Exiv2::ExifData&)>& change) {
    auto image = Exiv2::ImageFactory::open((dir / "two" / "DJI_0019.JPG").string());
    image->readMetadata();
    change(image->exifData());
    image->writeMetadata();
  };
  edit([](Exiv2::ExifData& exif) { exif["Exif.Image.Model"] = "FC6310"; });
  const CliResult cameras =
      RunCli("next --photos " + (dir / "two").string() + " --out " + (dir / "out").string());
  EXPECT_EQ(cameras.exit_code, 1);
  EXPECT_THAT(cameras.err, HasSubstr("DJI_0019.JPG: taken with DJI FC6310"));
  EXPECT_THAT(cameras.err, HasSubstr("one camera per run"));
  edit([](Exiv2::ExifData& exif) {
    for (auto it = exif.begin(); it != exif.end();) {
      it = it->groupName() == "GPSInfo" ? exif.erase(it) : std::next(it);
    }
    exif["Exif.Image.Model"] = "FC300S";
  });
  const CliResult no_gps =
      RunCli("next --photos " + (dir / "two").string() + " --out " + (dir / "out").string());
  EXPECT_EQ(no_gps.exit_code, 1);
  EXPECT_THAT(no_gps.err, HasSubstr("DJI_0019.JPG: has no GPS position"));
  fs::remove_all(dir);
}

}  // namespace
}  // namespace scanplan
