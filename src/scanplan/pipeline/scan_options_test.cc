#include "scanplan/pipeline/scan_options.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>

namespace scanplan {
namespace {

namespace fs = std::filesystem;
using nlohmann::ordered_json;
using ::testing::HasSubstr;

// Options with every field away from its default, where it has one.
ScanOptions Unusual() {
  ScanOptions o;
  o.scene = "/nonexistent/scene.obj";
  o.roi = Polygon2d::Rectangle(-10, -5, 20, 25);
  o.home = Eigen::Vector3d(-8, -4, 0.5);
  o.camera = Camera::FromHorizontalFov(800, 600, 1.1);
  o.survey.altitude_m = 35.0;
  o.survey.oblique = false;
  o.survey.sweep_heading_deg = 30.0;
  o.target_gsd_m_per_px = 0.015;
  o.clearance_m = 2.5;
  o.point_margin_m = 0.4;
  o.edge_extension_m = 1.0;
  o.point_rise_m = 1.2;
  o.max_iterations = 5;
  o.method = ScanMethod::kThesis;
  o.uncovered_targets = false;
  o.practical_angle_deg = 35.0;
  o.wide_angle_deg = 60.0;
  o.min_view_gain = 0.01;
  o.hypothesis_weight = 0.5;
  o.max_flight_time_s = 900.0;
  o.target_coverage = 0.9;
  o.min_coverage_gain = 0.01;
  o.coverage_spacing_m = 0.5;
  o.free_space.closing_cells = 1;
  o.free_space.erosion_cells = 3;
  o.recon.max_num_features = 1024;
  o.recon.guided_matching = false;
  o.baseline_qgc = true;
  o.baseline_recon = true;
  o.compare_thesis = true;
  o.write_report = false;
  o.seed = 18446744073709551615ull;  // the largest: scan.json keeps all 64 bits
  return o;
}

TEST(ScanOptionsJsonTest, RoundTripKeepsEveryField) {
  const ScanOptions options = Unusual();
  const ordered_json json = ScanOptionsToJson(options);
  const StatusOr<ScanOptions> read = ScanOptionsFromJson(json, "scan.json");
  ASSERT_TRUE(read.ok()) << read.status().ToString();
  EXPECT_EQ(ScanOptionsToJson(*read), json);
  EXPECT_EQ(read->seed, options.seed);
  EXPECT_EQ(read->method, ScanMethod::kThesis);
  EXPECT_FALSE(read->recon.guided_matching);
  EXPECT_EQ(*read->survey.sweep_heading_deg, 30.0);
  EXPECT_FALSE(read->survey.gsd_m_per_px.has_value());
  // The defaults too (the guided matcher's fields).
  ScanOptions defaults;
  defaults.scene = "x.obj";
  const StatusOr<ScanOptions> plain = ScanOptionsFromJson(ScanOptionsToJson(defaults), "scan.json");
  ASSERT_TRUE(plain.ok()) << plain.status().ToString();
  EXPECT_EQ(ScanOptionsToJson(*plain), ScanOptionsToJson(defaults));
}

TEST(ScanOptionsJsonTest, UnknownMissingAndMistypedFieldsAreNamed) {
  ordered_json json = ScanOptionsToJson(Unusual());
  json["clearence_m"] = 2.0;
  EXPECT_THAT(ScanOptionsFromJson(json, "w/scan.json").status().message(),
              HasSubstr("w/scan.json: clearence_m is not a known field"));
  json = ScanOptionsToJson(Unusual());
  json.erase("clearance_m");
  EXPECT_THAT(ScanOptionsFromJson(json, "w/scan.json").status().message(),
              HasSubstr("w/scan.json: clearance_m is missing"));
  json = ScanOptionsToJson(Unusual());
  json["survey"].erase("side_overlap");
  EXPECT_THAT(ScanOptionsFromJson(json, "w/scan.json").status().message(),
              HasSubstr("survey.side_overlap is missing"));
  json = ScanOptionsToJson(Unusual());
  json["recon"]["matcher"] = {{"guided", {{"max_ratio", 0.6}}}};
  EXPECT_THAT(ScanOptionsFromJson(json, "w/scan.json").status().message(),
              HasSubstr("recon.matcher.guided.max_epipolar_px is missing"));
  json = ScanOptionsToJson(Unusual());
  json["max_iterations"] = "3";
  EXPECT_THAT(ScanOptionsFromJson(json, "w/scan.json").status().message(),
              HasSubstr("max_iterations must be an integer"));
  json = ScanOptionsToJson(Unusual());
  json["method"] = "fast";
  EXPECT_THAT(ScanOptionsFromJson(json, "w/scan.json").status().message(),
              HasSubstr("unknown scan method \"fast\""));
  json = ScanOptionsToJson(Unusual());
  json["seed"] = -1;
  EXPECT_THAT(ScanOptionsFromJson(json, "w/scan.json").status().message(),
              HasSubstr("seed must be a non-negative integer"));
  // A value the options refuse is refused on read too.
  json = ScanOptionsToJson(Unusual());
  json["target_coverage"] = 1.5;
  EXPECT_THAT(ScanOptionsFromJson(json, "w/scan.json").status().message(),
              HasSubstr("ScanOptions::target_coverage = 1.5"));
  // Another file, or another version.
  EXPECT_THAT(ScanOptionsFromJson({{"format", "scanplan-views"}}, "w/scan.json").status().message(),
              HasSubstr("not a scan work folder's scan.json"));
  EXPECT_THAT(ScanOptionsFromJson({{"format", "scanplan-scan"}, {"version", 1}}, "w/scan.json")
                  .status()
                  .message(),
              HasSubstr("version 1 is not this scanplan's scan.json (version 2)"));
  EXPECT_EQ(ReadScanOptions("/nonexistent/work").status().code(), StatusCode::kNotFound);
}

TEST(ScanOptionsTest, AResumeMayChangeOnlyWhenToStopAndWhatToCompare) {
  const ScanOptions started = Unusual();
  ScanOptions now = started;
  now.max_iterations = 9;
  now.target_coverage = 0.99;
  now.min_coverage_gain = 0.0;
  now.baseline_qgc = false;
  now.baseline_recon = false;
  now.compare_thesis = false;
  now.write_report = true;
  EXPECT_TRUE(CheckResumable(started, now, "w/scan.json").ok());
  now = started;
  now.clearance_m = 3.0;
  const Status refused = CheckResumable(started, now, "w/scan.json");
  EXPECT_EQ(refused.code(), StatusCode::kFailedPrecondition);
  EXPECT_THAT(refused.message(),
              HasSubstr("w/scan.json: this work folder was started with clearance_m = 2.5, not 3"));
  now = started;
  now.survey.altitude_m = 50.0;
  EXPECT_THAT(CheckResumable(started, now, "w/scan.json").message(), HasSubstr("survey"));
}

TEST(ScanOptionsTest, NamesParseBack) {
  for (const ScanMethod method : {ScanMethod::kDefault, ScanMethod::kThesis}) {
    EXPECT_EQ(ParseScanMethod(ScanMethodName(method)).value(), method);
  }
  for (const StopReason reason : {StopReason::kMaxIterations, StopReason::kTargetCoverage,
                                  StopReason::kCoverageStalled, StopReason::kNoViews}) {
    EXPECT_EQ(ParseStopReason(StopReasonName(reason)).value(), reason);
  }
  EXPECT_EQ(StopReasonName(StopReason::kTargetCoverage), "target coverage met");
  EXPECT_THAT(ParseStopReason("tired").status().message(), HasSubstr("\"no views\""));
}

TEST(ScanOptionsTest, ThePresetsAreTheSimulatorsCameraAndAnObliqueSurvey) {
  const ScanOptions options;
  EXPECT_EQ(options.camera.width, 640);
  EXPECT_EQ(options.camera.height, 480);
  // 60 degrees across 640 px: f = 320 / tan 30 degrees.
  EXPECT_NEAR(options.camera.FocalLengthX(), 554.256, 1e-3);
  EXPECT_EQ(*options.survey.altitude_m, 40.0);
  EXPECT_TRUE(options.survey.oblique);
  EXPECT_TRUE(options.survey.Check().ok());
  EXPECT_DOUBLE_EQ(options.SurveyHeightM(), 40.0);
  EXPECT_EQ(options.Hover(), Eigen::Vector3d(0, 0, 3));
}

}  // namespace
}  // namespace scanplan
