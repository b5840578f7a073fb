#include "scanplan/pipeline/scan_view.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>

namespace scanplan {
namespace {

using ::testing::HasSubstr;

TEST(Base64Test, Rfc4648Vectors) {
  const std::pair<std::string, std::string> vectors[] = {{"", ""},
                                                         {"f", "Zg=="},
                                                         {"fo", "Zm8="},
                                                         {"foo", "Zm9v"},
                                                         {"foob", "Zm9vYg=="},
                                                         {"fooba", "Zm9vYmE="},
                                                         {"foobar", "Zm9vYmFy"}};
  for (const auto& [in, out] : vectors) EXPECT_EQ(Base64(in.data(), in.size()), out) << in;
  // Every byte value: 0xff 0x00 0x80 -> "/wCA".
  const unsigned char bytes[] = {0xff, 0x00, 0x80};
  EXPECT_EQ(Base64(bytes, 3), "/wCA");
}

// A flat n x n grid of unit squares, two triangles each, coloured by x.
TriangleMesh Grid(int n) {
  TriangleMesh mesh;
  for (int y = 0; y <= n; ++y) {
    for (int x = 0; x <= n; ++x) {
      mesh.positions.emplace_back(x, y, 0);
      mesh.colors.emplace_back(static_cast<float>(x) / n, 0.0f, 0.0f);
    }
  }
  auto v = [n](int x, int y) { return y * (n + 1) + x; };
  for (int y = 0; y < n; ++y) {
    for (int x = 0; x < n; ++x) {
      mesh.triangles.emplace_back(v(x, y), v(x + 1, y), v(x + 1, y + 1));
      mesh.triangles.emplace_back(v(x, y), v(x + 1, y + 1), v(x, y + 1));
    }
  }
  return mesh;
}

TEST(DecimateForDisplayTest, WithinTheLimitNothingChanges) {
  const TriangleMesh grid = Grid(10);  // 200 triangles
  const TriangleMesh same = DecimateForDisplay(grid, 200);
  EXPECT_EQ(same.positions, grid.positions);
  EXPECT_EQ(same.triangles, grid.triangles);
  EXPECT_EQ(same.colors, grid.colors);
}

TEST(DecimateForDisplayTest, FitsTheLimitAndKeepsTheShape) {
  const TriangleMesh grid = Grid(200);  // 80,000 triangles over 200 x 200 m
  const TriangleMesh small = DecimateForDisplay(grid, 10000);
  EXPECT_LE(small.num_triangles(), 10000u);
  // Each doubling of the cell leaves about a quarter of a grid's
  // triangles, so the first cell that fits keeps more than a fifth of the
  // limit.
  EXPECT_GT(small.num_triangles(), 2000u);
  ASSERT_TRUE(small.Validate().ok());
  ASSERT_EQ(small.colors.size(), small.positions.size());
  // Merged vertices are means of their cells: inside the grid, colours
  // still ramp with x.
  for (size_t i = 0; i < small.positions.size(); ++i) {
    const Eigen::Vector3d& p = small.positions[i];
    EXPECT_GE(p.x(), 0.0);
    EXPECT_LE(p.x(), 200.0);
    EXPECT_EQ(p.z(), 0.0);
    EXPECT_NEAR(small.colors[i].x(), p.x() / 200.0, 1e-4);
  }
  // Deterministic.
  const TriangleMesh again = DecimateForDisplay(grid, 10000);
  EXPECT_EQ(again.positions, small.positions);
  EXPECT_EQ(again.triangles, small.triangles);
}

TEST(ScanViewOptionsTest, DefaultsAreValidAndBadValuesNamed) {
  EXPECT_TRUE(ScanViewOptions{}.Check().ok());
  EXPECT_THAT(ScanViewOptions{.max_triangles = 10}.Check().message(),
              HasSubstr("ScanViewOptions::max_triangles = 10"));
  EXPECT_THAT(ScanViewOptions{.thumbnail_width_px = 8}.Check().message(),
              HasSubstr("thumbnail_width_px = 8"));
}

TEST(WriteScanViewTest, NotAWorkFolder) {
  const StatusOr<ScanViewSummary> summary =
      WriteScanView("/nonexistent/work", "/tmp/unused_scan_view", ScanViewOptions{});
  ASSERT_FALSE(summary.ok());
  EXPECT_EQ(summary.status().code(), StatusCode::kNotFound);
  EXPECT_THAT(summary.status().message(), HasSubstr("/nonexistent/work/scan.json"));
}

}  // namespace
}  // namespace scanplan
