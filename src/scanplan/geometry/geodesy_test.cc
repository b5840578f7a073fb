#include "scanplan/geometry/geodesy.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <thread>
#include <vector>

namespace scanplan {
namespace {

using ::testing::HasSubstr;

constexpr double kWgs84A = 6378137.0;  // equatorial radius, m
constexpr double kRadToDeg = 180.0 / std::numbers::pi;

EnuFrame MustCreate(const GeodeticPoint& origin) {
  StatusOr<EnuFrame> frame = EnuFrame::Create(origin);
  SCANPLAN_CHECK_OK(frame.status());
  return *frame;
}

// Skips the test when the EGM96 grid is not installed (it is a system
// package, not test data).
#define SKIP_WITHOUT_EGM96()                                              \
  do {                                                                    \
    const StatusOr<double> probe = GeoidUndulationM(0, 0);                \
    if (probe.status().code() == StatusCode::kFailedPrecondition) {       \
      GTEST_FAIL() << "EGM96 grid missing: " << probe.status().message(); \
    }                                                                     \
  } while (false)

TEST(EnuFrameTest, CreateRejectsBadOrigins) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  struct Case {
    GeodeticPoint origin;
    std::string message;
  };
  const Case cases[] = {
      {{.latitude_deg = 91}, "ENU origin: latitude_deg = 91 is outside [-90, 90]"},
      {{.latitude_deg = -90.5}, "latitude_deg = -90.5 is outside [-90, 90]"},
      {{.latitude_deg = nan}, "latitude_deg = nan is outside"},
      {{.longitude_deg = 181}, "ENU origin: longitude_deg = 181 is outside [-180, 180]"},
      {{.longitude_deg = 270}, "subtract 360"},
      {{.longitude_deg = -std::numeric_limits<double>::infinity()}, "longitude_deg = -inf"},
      {{.height_m = nan}, "ENU origin: height_m = nan is not finite"},
  };
  for (const Case& c : cases) {
    const StatusOr<EnuFrame> frame = EnuFrame::Create(c.origin);
    ASSERT_FALSE(frame.ok()) << c.message;
    EXPECT_EQ(frame.status().code(), StatusCode::kInvalidArgument);
    EXPECT_THAT(frame.status().message(), HasSubstr(c.message));
  }
}

TEST(EnuFrameTest, AcceptsTheBounds) {
  for (const double lat : {-90.0, 90.0}) {
    for (const double lon : {-180.0, 180.0}) {
      EXPECT_TRUE(EnuFrame::Create({.latitude_deg = lat, .longitude_deg = lon}).ok());
    }
  }
}

TEST(EnuFrameTest, OriginIsZero) {
  const GeodeticPoint origin{.latitude_deg = 48.1517, .longitude_deg = 17.0735, .height_m = 140};
  const EnuFrame frame = MustCreate(origin);
  EXPECT_LT(frame.EnuFromGeodetic(origin).norm(), 1e-9);
  EXPECT_EQ(frame.Origin().latitude_deg, 48.1517);
}

TEST(EnuFrameTest, ThousandMetresEastAtTheEquator) {
  // At (0, 0, 0) the frame's east axis is ECEF y, up is ECEF x. The point
  // 1000 m east on the tangent plane is ECEF (a, 1000, 0): latitude 0,
  // longitude atan(1000 / a) = 0.0089831 deg, height sqrt(a^2 + 1000^2) - a.
  const EnuFrame frame = MustCreate({});
  const GeodeticPoint point = frame.GeodeticFromEnu(Eigen::Vector3d(1000, 0, 0));
  EXPECT_NEAR(point.latitude_deg, 0.0, 1e-12);
  EXPECT_NEAR(point.longitude_deg, std::atan(1000 / kWgs84A) * kRadToDeg, 1e-12);
  EXPECT_NEAR(point.longitude_deg, 0.008983, 1e-6);
  EXPECT_NEAR(point.height_m, std::hypot(kWgs84A, 1000.0) - kWgs84A, 1e-6);  // 7.8 cm
  // West is negative, and the geodetic point maps back.
  EXPECT_LT(frame.GeodeticFromEnu(Eigen::Vector3d(-1000, 0, 0)).longitude_deg, 0.0);
  EXPECT_LT((frame.EnuFromGeodetic(point) - Eigen::Vector3d(1000, 0, 0)).norm(), 1e-9);
}

TEST(EnuFrameTest, NorthAndUp) {
  // 1000 m north at the equator: about 1000 m over the meridian radius
  // a (1 - e^2) = 6335439 m there, 0.0090437 deg.
  const EnuFrame frame = MustCreate({.height_m = 100});
  const GeodeticPoint north = frame.GeodeticFromEnu(Eigen::Vector3d(0, 1000, 0));
  EXPECT_NEAR(north.latitude_deg, 1000.0 / 6335439.0 * kRadToDeg, 1e-6);
  EXPECT_NEAR(north.longitude_deg, 0.0, 1e-12);
  // Straight up only changes the height.
  const GeodeticPoint up = frame.GeodeticFromEnu(Eigen::Vector3d(0, 0, 250));
  EXPECT_NEAR(up.latitude_deg, 0.0, 1e-12);
  EXPECT_NEAR(up.longitude_deg, 0.0, 1e-12);
  EXPECT_NEAR(up.height_m, 350.0, 1e-9);
}

TEST(EnuFrameTest, RoundTripsWithinAMicrometre) {
  for (const GeodeticPoint& origin :
       {GeodeticPoint{.latitude_deg = 48.1517, .longitude_deg = 17.0735, .height_m = 140},
        GeodeticPoint{.latitude_deg = -33.86, .longitude_deg = 151.21, .height_m = 25},
        GeodeticPoint{.latitude_deg = 0.0, .longitude_deg = 179.99, .height_m = 0},
        GeodeticPoint{.latitude_deg = 78.2, .longitude_deg = -15.6, .height_m = -30}}) {
    const EnuFrame frame = MustCreate(origin);
    double max_error_m = 0.0;
    for (double x = -5000; x <= 5000; x += 1250) {
      for (double y = -5000; y <= 5000; y += 1250) {
        for (const double z : {-50.0, 0.0, 120.0, 1000.0}) {
          const Eigen::Vector3d enu(x, y, z);
          const GeodeticPoint geo = frame.GeodeticFromEnu(enu);
          ASSERT_TRUE(CheckGeodeticPoint(geo, "round trip").ok());
          max_error_m = std::max(max_error_m, (frame.EnuFromGeodetic(geo) - enu).norm());
        }
      }
    }
    EXPECT_LT(max_error_m, 1e-6) << "origin " << origin.latitude_deg << ", "
                                 << origin.longitude_deg;
  }
}

TEST(EnuFrameTest, WorksAtThePole) {
  const EnuFrame frame = MustCreate({.latitude_deg = 90, .height_m = 10});
  const Eigen::Vector3d enu(300, -400, 20);
  EXPECT_LT((frame.EnuFromGeodetic(frame.GeodeticFromEnu(enu)) - enu).norm(), 1e-6);
}

TEST(CheckGeodeticPointTest, NamesWhat) {
  const Status status = CheckGeodeticPoint({.latitude_deg = 100}, "waypoint 3");
  EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(status.message(), HasSubstr("waypoint 3: latitude_deg = 100"));
  EXPECT_TRUE(CheckGeodeticPoint({.latitude_deg = 10, .longitude_deg = -170}, "p").ok());
}

// NGA's EGM96 test points (lat, lon in [0, 360), N in m, from the
// spherical-harmonic model), next to PROJ 9.1.1's own `cct` with the same
// pipeline (+proj=vgridshift +grids=egm96_15.gtx +multiplier=1).
struct GeoidPoint {
  double latitude_deg;
  double longitude_0_360_deg;
  double nga_undulation_m;
  double cct_undulation_m;
};
constexpr GeoidPoint kNgaPoints[] = {
    {38.6281550, 269.7791550, -31.628, -31.608983}, {-14.6212170, 305.0211140, -2.969, -2.965771},
    {46.8743190, 102.4487290, -43.575, -43.616627}, {-23.6174460, 133.8747120, 15.871, 15.926871},
    {38.6254730, 359.9995000, 50.066, 50.035957},   {-0.4667440, 0.0023000, 17.329, 17.336138},
};

double ToPlusMinus180(double longitude_deg) {
  return longitude_deg > 180.0 ? longitude_deg - 360.0 : longitude_deg;
}

TEST(GeoidTest, MatchesNgaTestPoints) {
  SKIP_WITHOUT_EGM96();
  double max_error_m = 0.0;
  for (const GeoidPoint& p : kNgaPoints) {
    const StatusOr<double> n =
        GeoidUndulationM(p.latitude_deg, ToPlusMinus180(p.longitude_0_360_deg));
    ASSERT_TRUE(n.ok()) << n.status().ToString();
    // The 15' grid, bilinearly interpolated, against the full model.
    EXPECT_NEAR(*n, p.nga_undulation_m, 0.07) << p.latitude_deg << ", " << p.longitude_0_360_deg;
    // PROJ's command line tool gives the same numbers.
    EXPECT_NEAR(*n, p.cct_undulation_m, 1e-5);
    max_error_m = std::max(max_error_m, std::abs(*n - p.nga_undulation_m));
  }
  // Measured: 0.056 m, at (-23.617, 133.875) in central Australia.
  EXPECT_LT(max_error_m, 0.06);
  RecordProperty("max_error_vs_nga_m", std::to_string(max_error_m));
}

TEST(GeoidTest, AmslAndEllipsoidalHeights) {
  SKIP_WITHOUT_EGM96();
  // First NGA point: N = -31.609 m (the geoid is below the ellipsoid), so
  // 100 m AMSL is 68.391 m above the ellipsoid.
  const double lat = 38.6281550;
  const double lon = ToPlusMinus180(269.7791550);
  const StatusOr<double> h = EllipsoidalFromAmslM(lat, lon, 100.0);
  ASSERT_TRUE(h.ok()) << h.status().ToString();
  EXPECT_NEAR(*h, 100.0 - 31.608983, 1e-5);
  const StatusOr<double> amsl = AmslFromEllipsoidalM(lat, lon, *h);
  ASSERT_TRUE(amsl.ok());
  EXPECT_NEAR(*amsl, 100.0, 1e-9);
}

TEST(GeoidTest, ContinuousAcrossTheDateLine) {
  SKIP_WITHOUT_EGM96();
  for (const double lat : {-60.0, 0.0, 45.5, 89.9}) {
    const StatusOr<double> east = GeoidUndulationM(lat, 180.0);
    const StatusOr<double> west = GeoidUndulationM(lat, -180.0);
    ASSERT_TRUE(east.ok() && west.ok()) << east.status().ToString() << west.status().ToString();
    EXPECT_NEAR(*east, *west, 1e-6) << lat;
    const StatusOr<double> near_east = GeoidUndulationM(lat, 179.999);
    ASSERT_TRUE(near_east.ok());
    EXPECT_NEAR(*east, *near_east, 0.05) << lat;
  }
  // The poles are on the grid.
  EXPECT_TRUE(GeoidUndulationM(90.0, 0.0).ok());
  EXPECT_TRUE(GeoidUndulationM(-90.0, 0.0).ok());
}

TEST(GeoidTest, RejectsBadCoordinates) {
  StatusOr<double> n = GeoidUndulationM(95.0, 0.0);
  EXPECT_EQ(n.status().code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(n.status().message(), HasSubstr("latitude_deg = 95 is outside [-90, 90]"));
  n = GeoidUndulationM(10.0, 269.8);
  EXPECT_EQ(n.status().code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(n.status().message(), HasSubstr("longitude_deg = 269.8 is outside [-180, 180]"));
  n = EllipsoidalFromAmslM(10, 10, std::numeric_limits<double>::quiet_NaN());
  EXPECT_EQ(n.status().code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(n.status().message(), HasSubstr("height_amsl_m = nan is not finite"));
  n = AmslFromEllipsoidalM(10, 10, std::numeric_limits<double>::infinity());
  EXPECT_THAT(n.status().message(), HasSubstr("height_ellipsoidal_m = inf is not finite"));
}

TEST(GeoidTest, MissingGridIsAFailedPrecondition) {
  const StatusOr<double> n = GeoidUndulationM(10.0, 20.0, "scanplan_no_such_geoid.gtx");
  ASSERT_FALSE(n.ok());
  EXPECT_EQ(n.status().code(), StatusCode::kFailedPrecondition);
  EXPECT_THAT(n.status().message(), HasSubstr("scanplan_no_such_geoid.gtx"));
  EXPECT_THAT(n.status().message(), HasSubstr("apt-get install proj-data"));
}

TEST(GeoidTest, SameAnswersFromManyThreads) {
  SKIP_WITHOUT_EGM96();
  std::vector<double> expected;
  for (const GeoidPoint& p : kNgaPoints) {
    expected.push_back(*GeoidUndulationM(p.latitude_deg, ToPlusMinus180(p.longitude_0_360_deg)));
  }
  std::vector<std::vector<double>> results(4);
  std::vector<std::thread> threads;
  threads.reserve(4);
  for (int t = 0; t < 4; ++t) {
    threads.emplace_back([&results, t] {
      for (int repeat = 0; repeat < 50; ++repeat) {
        for (const GeoidPoint& p : kNgaPoints) {
          const StatusOr<double> n =
              GeoidUndulationM(p.latitude_deg, ToPlusMinus180(p.longitude_0_360_deg));
          results[t].push_back(n.ok() ? *n : std::numeric_limits<double>::quiet_NaN());
        }
      }
    });
  }
  for (std::thread& thread : threads) thread.join();
  for (int t = 0; t < 4; ++t) {
    ASSERT_EQ(results[t].size(), 50 * expected.size());
    for (size_t i = 0; i < results[t].size(); ++i) {
      EXPECT_EQ(results[t][i], expected[i % expected.size()]) << "thread " << t << " call " << i;
    }
  }
}

}  // namespace
}  // namespace scanplan
