// `scanplan recon --gps-exif` on real photos (issue 4): the 18 Brighton Beach
// nadir photos of a DJI Phantom 3 (../shared/data/drone/brighton_beach),
// downscaled to 1000 px for features, full SfM georeferenced from their EXIF
// GPS alone. The sparse points are compared with OpenDroneMap's point cloud
// of the same flight (UTM 15N with an offset, heights as in the EXIF).
// Slow (COLMAP, about 2 minutes on 2 cores); CTest label "slow".

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <GeographicLib/UTMUPS.hpp>
#include <algorithm>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cli_runner.h"
#include "scanplan/geometry/geodesy.h"
#include "scanplan/geometry/point_kd_tree.h"
#include "scanplan/io/colmap_model.h"
#include "scanplan/io/mesh_io.h"

namespace scanplan {
namespace {

namespace fs = std::filesystem;
using ::scanplan::testing::CliResult;
using ::scanplan::testing::ReadWholeFile;
using ::scanplan::testing::RunCli;
using ::testing::HasSubstr;

const fs::path kData = fs::path(SCANPLAN_SHARED_DATA_DIR) / "drone" / "brighton_beach";

TEST(ReconBrightonTest, RealPhotosRegisterAndLieOnTheOdmCloud) {
  if (!fs::exists(kData / "images")) {
    GTEST_FAIL() << "real data absent: " << kData << " (see ../shared/data/README.md)";
  }
  const fs::path out =
      fs::temp_directory_path() / ("scanplan_recon_brighton_" + std::to_string(::getpid()));
  fs::remove_all(out);
  const CliResult run = RunCli("recon --gps-exif --images " + (kData / "images").string() +
                               " --max-image-size 1000 --out " + out.string());
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const nlohmann::json report = nlohmann::json::parse(ReadWholeFile(out / "report.json"));
  std::printf("brighton: %s\n", report.dump().c_str());
  EXPECT_EQ(report["images"]["total"], 18);
  EXPECT_GE(report["images"]["registered"].get<int>(), 16);
  EXPECT_GT(report["points"]["count"].get<int>(), 1000);
  EXPECT_LT(report["points"]["mean_reprojection_error_px"].get<double>(), 1.5);
  // Consumer GPS: the georeferencing fits the camera positions to metres.
  EXPECT_LT(report["alignment"]["rmse_m"].get<double>(), 3.0);
  EXPECT_GE(report["alignment"]["inliers"].get<int>(), 12);

  // Sparse points -> WGS84 -> UTM 15N with the cloud's offset.
  const auto frame = EnuFrame::Create({.latitude_deg = report["origin"]["latitude_deg"],
                                       .longitude_deg = report["origin"]["longitude_deg"],
                                       .height_m = report["origin"]["height_m"]});
  ASSERT_TRUE(frame.ok());
  const auto model = ReadColmapModel(out / "sparse");
  ASSERT_TRUE(model.ok()) << model.status().message();
  const auto cloud = ReadPointCloud(kData / "pointcloud" / "brighton_pointcloud_every4th.ply");
  ASSERT_TRUE(cloud.ok()) << cloud.status().message();
  const Vector3dCloud adaptor{.points = &cloud->positions};
  PointKdTree tree(3, adaptor, nanoflann::KDTreeSingleIndexAdaptorParams(kPointKdTreeLeafSize));
  std::vector<double> distances;
  Eigen::Vector3d sum_offset = Eigen::Vector3d::Zero();
  for (const auto& [id, point] : model->points3d) {
    const GeodeticPoint geodetic = frame->GeodeticFromEnu(point.xyz);
    int zone = 15;
    bool north = true;
    double easting = 0, northing = 0;
    GeographicLib::UTMUPS::Forward(geodetic.latitude_deg, geodetic.longitude_deg, zone, north,
                                   easting, northing, 15);
    const Eigen::Vector3d in_cloud(easting - 576661, northing - 5188114, geodetic.height_m);
    unsigned index = 0;
    double squared = 0;
    tree.knnSearch(in_cloud.data(), 1, &index, &squared);
    distances.push_back(std::sqrt(squared));
    sum_offset += cloud->positions[index] - in_cloud;
  }
  ASSERT_FALSE(distances.empty());
  std::sort(distances.begin(), distances.end());
  const double median = distances[distances.size() / 2];
  const double p90 = distances[distances.size() * 9 / 10];
  const Eigen::Vector3d mean_offset = sum_offset / static_cast<double>(distances.size());
  std::printf(
      "brighton: %zu sparse points, distance to the ODM cloud median %.3f m, p90 %.3f m; mean "
      "offset to it (east, north, up) %.3f %.3f %.3f m\n",
      distances.size(), median, p90, mean_offset.x(), mean_offset.y(), mean_offset.z());
  // Measured: median 1.99 m, p90 2.22 m; the offset is almost all vertical
  // (0.11 m east, -0.01 m north, 1.86 m up): horizontally the GPS fit is
  // decimetre-good, vertically the depth scales with the focal length, held
  // at COLMAP's EXIF prior (2286 px), which a nadir flight over flat ground
  // cannot correct (refining it drifts to 2796 px and a 10 m offset).
  EXPECT_LT(median, 3.0);
  EXPECT_LT(mean_offset.head<2>().norm(), 1.0);
  fs::remove_all(out);
}

}  // namespace
}  // namespace scanplan
