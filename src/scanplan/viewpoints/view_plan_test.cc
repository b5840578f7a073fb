#include "scanplan/viewpoints/view_plan.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "scanplan/viewpoints/test_scene.h"

namespace scanplan {
namespace {

namespace fs = std::filesystem;
using nlohmann::ordered_json;
using ::scanplan::viewpoints_test::TestCamera;
using ::testing::HasSubstr;

ViewPlan SamplePlan() {
  ViewPlan plan{.camera = TestCamera(),
                .gsd_m_per_px = 0.01,
                .clearance_m = 2.0,
                .home = Eigen::Vector3d(-5, 0, 1)};
  plan.views.push_back({.id = 0,
                        .position = Eigen::Vector3d(15, 5, 5),
                        .look_at = Eigen::Vector3d(10, 5, 5),
                        .yaw_deg = 270.0,
                        .gimbal_pitch_deg = 0.0,
                        .cluster = 0});
  plan.views.push_back({.id = 1,
                        .position = Eigen::Vector3d(5, 5, 15.5),
                        .look_at = Eigen::Vector3d(5, 5, 10),
                        .yaw_deg = 0.0,
                        .gimbal_pitch_deg = -90.0,
                        .cluster = 1});
  plan.report = {{"method", "coverage"}, {"candidates", 12}};
  return plan;
}

TEST(ViewPlanTest, RoundTripsThroughAFileByteForByte) {
  const fs::path dir = fs::temp_directory_path() / "scanplan_view_plan_test";
  fs::remove_all(dir);
  const ViewPlan plan = SamplePlan();
  ASSERT_TRUE(WriteViewPlan(plan, dir / "views.json").ok());
  const StatusOr<ViewPlan> read = ReadViewPlan(dir / "views.json");
  ASSERT_TRUE(read.ok()) << read.status().ToString();
  EXPECT_EQ(read->camera.params, plan.camera.params);
  EXPECT_EQ(read->gsd_m_per_px, 0.01);
  EXPECT_EQ(read->clearance_m, 2.0);
  ASSERT_TRUE(read->home.has_value());
  EXPECT_EQ(*read->home, Eigen::Vector3d(-5, 0, 1));
  ASSERT_EQ(read->views.size(), 2u);
  EXPECT_EQ(read->views[1].position, Eigen::Vector3d(5, 5, 15.5));
  EXPECT_EQ(read->views[1].gimbal_pitch_deg, -90.0);
  EXPECT_EQ(read->views[1].cluster, 1);
  EXPECT_EQ(read->report["method"], "coverage");
  EXPECT_EQ(ViewPlanToJson(*read).dump(2), ViewPlanToJson(plan).dump(2));
  fs::remove_all(dir);
}

TEST(ViewPlanTest, BadFieldsAreNamedWithTheirPath) {
  struct Case {
    std::function<void(ordered_json&)> edit;
    std::string substring;
  };
  const std::vector<Case> cases = {
      {[](ordered_json& j) { j["format"] = "scanplan-mission"; }, "expected \"scanplan-views\""},
      {[](ordered_json& j) { j["version"] = 2; }, "version 2 is not supported"},
      {[](ordered_json& j) { j["gsd_m_per_px"] = 0; }, "gsd_m_per_px = 0 must be > 0"},
      {[](ordered_json& j) { j["views"][1]["yaw_deg"] = 360; }, "views[1].yaw_deg = 360"},
      {[](ordered_json& j) { j["views"][0]["position"] = "x"; }, "views[0].position must be"},
      {[](ordered_json& j) { j["views"][1]["id"] = 5; }, "views[1].id = 5 must be 1"},
      {[](ordered_json& j) { j["camera"]["model"] = "FISH"; }, "camera.model \"FISH\""},
      {[](ordered_json& j) { j.erase("views"); }, "views must be an array"},
  };
  for (const Case& c : cases) {
    ordered_json json = ViewPlanToJson(SamplePlan());
    c.edit(json);
    const StatusOr<ViewPlan> read = ViewPlanFromJson(json, "v.json");
    EXPECT_EQ(read.status().code(), StatusCode::kInvalidArgument) << c.substring;
    EXPECT_THAT(read.status().message(), HasSubstr("v.json: "));
    EXPECT_THAT(read.status().message(), HasSubstr(c.substring));
  }
}

TEST(ViewPlanTest, MissingAndBrokenFiles) {
  const fs::path dir = fs::temp_directory_path() / "scanplan_view_plan_test_bad";
  fs::create_directories(dir);
  EXPECT_EQ(ReadViewPlan(dir / "none.json").status().code(), StatusCode::kNotFound);
  std::ofstream(dir / "broken.json") << "{\"format\": ";
  const StatusOr<ViewPlan> broken = ReadViewPlan(dir / "broken.json");
  EXPECT_EQ(broken.status().code(), StatusCode::kDataLoss);
  EXPECT_THAT(broken.status().message(), HasSubstr("broken.json: not valid JSON"));
  fs::remove_all(dir);
}

}  // namespace
}  // namespace scanplan
