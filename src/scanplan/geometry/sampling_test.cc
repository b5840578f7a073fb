#include "scanplan/geometry/sampling.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "scanplan/geometry/primitives.h"

namespace scanplan {
namespace {

using ::testing::HasSubstr;

TriangleMesh MakeUnitSquare() {
  TriangleMesh mesh;
  mesh.positions = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  mesh.triangles = {{0, 1, 2}, {0, 2, 3}};
  return mesh;
}

// Samples per face (triangles 2f and 2f + 1).
std::vector<int> CountPerFace(const std::vector<SurfaceSample>& samples) {
  std::vector<int> counts(6, 0);
  for (const SurfaceSample& s : samples) ++counts[s.triangle / 2];
  return counts;
}

TEST(SurfaceSamplingOptionsTest, DefaultsAreValid) {
  EXPECT_TRUE(SurfaceSamplingOptions().Check().ok());
}

TEST(SurfaceSamplingOptionsTest, CheckNamesTheBadField) {
  Status status = SurfaceSamplingOptions{.count = -1}.Check();
  EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(status.message(), HasSubstr("SurfaceSamplingOptions::count = -1 must be >= 0"));

  status = SurfaceSamplingOptions{.density_per_m2 = -2}.Check();
  EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(status.message(), HasSubstr("SurfaceSamplingOptions::density_per_m2 = -2"));

  status =
      SurfaceSamplingOptions{.density_per_m2 = std::numeric_limits<double>::quiet_NaN()}.Check();
  EXPECT_THAT(status.message(), HasSubstr("density_per_m2 = nan must be finite"));

  status = SurfaceSamplingOptions{.max_count = -5}.Check();
  EXPECT_THAT(status.message(), HasSubstr("SurfaceSamplingOptions::max_count = -5"));

  status = SurfaceSamplingOptions{.method = static_cast<SurfaceSamplingMethod>(7)}.Check();
  EXPECT_THAT(status.message(), HasSubstr("SurfaceSamplingOptions::method = 7 is unknown"));
}

class SampleSurfaceTest : public ::testing::TestWithParam<SurfaceSamplingMethod> {};

INSTANTIATE_TEST_SUITE_P(Methods, SampleSurfaceTest,
                         ::testing::Values(SurfaceSamplingMethod::kStratified,
                                           SurfaceSamplingMethod::kIndependent),
                         [](const auto& info) {
                           return info.param == SurfaceSamplingMethod::kStratified ? "Stratified"
                                                                                   : "Independent";
                         });

TEST_P(SampleSurfaceTest, SamplesLieOnTheirTrianglesWithTheirNormals) {
  TriangleMesh mesh = MakeBox({0, 0, 0}, {1, 2, 3});
  // A tilted triangle as well, so the test is not all axis-aligned.
  mesh.positions.push_back({5, 0, 0});
  mesh.positions.push_back({6, 1, 2});
  mesh.positions.push_back({5, 3, 1});
  mesh.triangles.push_back({8, 9, 10});
  const std::vector<SurfaceSample> samples =
      SampleSurface(mesh, {.count = 2000, .method = GetParam(), .seed = 3});
  ASSERT_EQ(samples.size(), 2000u);
  for (const SurfaceSample& s : samples) {
    ASSERT_GE(s.triangle, 0);
    ASSERT_LT(s.triangle, static_cast<int>(mesh.num_triangles()));
    const Eigen::Vector3i& tri = mesh.triangles[s.triangle];
    const Eigen::Vector3d a = mesh.positions[tri[0]];
    const Eigen::Vector3d b = mesh.positions[tri[1]];
    const Eigen::Vector3d c = mesh.positions[tri[2]];
    const Eigen::Vector3d cross = (b - a).cross(c - a);
    EXPECT_LT((s.normal - cross.normalized()).norm(), 1e-12);
    EXPECT_NEAR(s.normal.dot(s.position - a), 0.0, 1e-12);  // in the plane
    // Barycentric coordinates in [0, 1]: each sub-triangle has the same orientation.
    const double total = cross.squaredNorm();
    const double beta = (s.position - a).cross(c - a).dot(cross) / total;
    const double gamma = (b - a).cross(s.position - a).dot(cross) / total;
    EXPECT_GE(beta, -1e-12);
    EXPECT_GE(gamma, -1e-12);
    EXPECT_LE(beta + gamma, 1 + 1e-12);
  }
}

TEST_P(SampleSurfaceTest, SameSeedSameSamples) {
  const TriangleMesh mesh = MakeBox({0, 0, 0}, {1, 2, 3});
  const SurfaceSamplingOptions options{.count = 500, .method = GetParam(), .seed = 42};
  const std::vector<SurfaceSample> a = SampleSurface(mesh, options);
  const std::vector<SurfaceSample> b = SampleSurface(mesh, options);
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].position, b[i].position) << i;
    EXPECT_EQ(a[i].triangle, b[i].triangle) << i;
  }
  SurfaceSamplingOptions other_seed = options;
  other_seed.seed = 43;
  EXPECT_NE(SampleSurface(mesh, other_seed)[0].position, a[0].position);
}

TEST_P(SampleSurfaceTest, EmptyAndAreaLessMeshesGiveNoSamples) {
  EXPECT_TRUE(SampleSurface(TriangleMesh(), {.method = GetParam()}).empty());
  TriangleMesh degenerate;
  degenerate.positions = {{0, 0, 0}, {1, 1, 1}, {2, 2, 2}};
  degenerate.triangles = {{0, 1, 2}, {0, 0, 1}};
  EXPECT_TRUE(SampleSurface(degenerate, {.method = GetParam()}).empty());
  EXPECT_EQ(SurfaceSampleCount(degenerate, {}), 0);
  EXPECT_TRUE(SampleSurface(MakeUnitSquare(), {.count = 0, .method = GetParam()}).empty());
}

TEST_P(SampleSurfaceTest, DegenerateTrianglesGetNoSamples) {
  // Zero-area triangles first, between and last.
  TriangleMesh mesh = MakeUnitSquare();
  mesh.positions.push_back({3, 3, 3});
  mesh.triangles = {{4, 4, 4}, {0, 1, 2}, {0, 0, 1}, {0, 2, 3}, {1, 1, 4}};
  const std::vector<SurfaceSample> samples =
      SampleSurface(mesh, {.count = 1000, .method = GetParam()});
  ASSERT_EQ(samples.size(), 1000u);
  int first = 0;
  for (const SurfaceSample& s : samples) {
    ASSERT_TRUE(s.triangle == 1 || s.triangle == 3) << s.triangle;
    first += s.triangle == 1;
  }
  EXPECT_NEAR(first, 500, GetParam() == SurfaceSamplingMethod::kStratified ? 1 : 80);
}

TEST(SampleSurfaceTest, StratifiedCountsPerFaceMatchAreasExactly) {
  // Face areas of a 1 x 2 x 3 box: z faces 2, y faces 3, x faces 6 (sum 22).
  // 2200 samples: 200, 300, 600 per face, each triangle floor or ceil of its
  // share, so a face is off by at most 1.
  const std::vector<SurfaceSample> samples =
      SampleSurface(MakeBox({0, 0, 0}, {1, 2, 3}), {.count = 2200, .seed = 9});
  ASSERT_EQ(samples.size(), 2200u);
  const std::vector<int> counts = CountPerFace(samples);
  const int expected[6] = {200, 200, 300, 300, 600, 600};
  for (int f = 0; f < 6; ++f) EXPECT_NEAR(counts[f], expected[f], 1) << "face " << f;
}

TEST(SampleSurfaceTest, IndependentCountsPerFaceMatchAreaRatios) {
  // 22000 samples: expected 2000, 3000, 6000 per face; binomial standard
  // deviations 43, 52, 67; allow 5 of them.
  const std::vector<SurfaceSample> samples =
      SampleSurface(MakeBox({0, 0, 0}, {1, 2, 3}),
                    {.count = 22000, .method = SurfaceSamplingMethod::kIndependent, .seed = 9});
  ASSERT_EQ(samples.size(), 22000u);
  const std::vector<int> counts = CountPerFace(samples);
  const double expected[6] = {2000, 2000, 3000, 3000, 6000, 6000};
  for (int f = 0; f < 6; ++f) {
    const double sigma = std::sqrt(22000 * (expected[f] / 22000) * (1 - expected[f] / 22000));
    EXPECT_NEAR(counts[f], expected[f], 5 * sigma) << "face " << f;
  }
}

TEST(SampleSurfaceTest, DensityReplacesCountAndMaxCountCuts) {
  const TriangleMesh cube = MakeBox({0, 0, 0}, {1, 1, 1});  // area 6
  EXPECT_EQ(SurfaceSampleCount(cube, {.count = 7, .density_per_m2 = 100}), 600);
  EXPECT_EQ(SampleSurface(cube, {.count = 7, .density_per_m2 = 100}).size(), 600u);
  EXPECT_EQ(SurfaceSampleCount(cube, {.density_per_m2 = 0.25}), 2);  // round(1.5)
  EXPECT_EQ(SurfaceSampleCount(cube, {.count = 7}), 7);
  EXPECT_EQ(SurfaceSampleCount(cube, {.density_per_m2 = 1e12, .max_count = 1000}), 1000);
  EXPECT_EQ(SampleSurface(cube, {.count = 5000, .max_count = 10}).size(), 10u);
}

TEST(SampleSurfaceTest, StratifiedSpreadsInsideOneTriangle) {
  // One large right triangle (0,0)-(1,0)-(0,1): the fraction of samples in
  // x + y < 0.5 must be close to its area share, 1/4, even though all
  // samples share one triangle.
  TriangleMesh mesh;
  mesh.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  mesh.triangles = {{0, 1, 2}};
  for (uint64_t seed = 1; seed <= 5; ++seed) {
    const std::vector<SurfaceSample> samples = SampleSurface(mesh, {.count = 400, .seed = seed});
    int inside = 0;
    for (const SurfaceSample& s : samples) inside += s.position.x() + s.position.y() < 0.5;
    EXPECT_NEAR(inside, 100, 3) << "seed " << seed;
  }
}

// Spread of the estimate of an area fraction over many seeds: the region
// x < 0.3, y < 0.7 of the unit square (area 0.21) from 256 samples.
double FractionVariance(SurfaceSamplingMethod method, int count, int seeds) {
  const TriangleMesh square = MakeUnitSquare();
  double sum = 0.0;
  double sum_sq = 0.0;
  for (int seed = 1; seed <= seeds; ++seed) {
    const std::vector<SurfaceSample> samples =
        SampleSurface(square, {.count = count, .method = method, .seed = uint64_t(seed)});
    int inside = 0;
    for (const SurfaceSample& s : samples) inside += s.position.x() < 0.3 && s.position.y() < 0.7;
    const double fraction = static_cast<double>(inside) / count;
    sum += fraction;
    sum_sq += fraction * fraction;
  }
  const double mean = sum / seeds;
  EXPECT_NEAR(mean, 0.21, 0.01) << "biased";
  return sum_sq / seeds - mean * mean;
}

TEST(SampleSurfaceTest, StratifiedHasLowerVarianceThanIndependent) {
  const int count = 256;
  const double independent = FractionVariance(SurfaceSamplingMethod::kIndependent, count, 400);
  const double stratified = FractionVariance(SurfaceSamplingMethod::kStratified, count, 400);
  // Independent: p (1 - p) / N = 0.21 * 0.79 / 256 = 6.5e-4.
  EXPECT_NEAR(independent, 0.21 * 0.79 / count, 2.5e-4);
  EXPECT_LT(stratified, 0.2 * independent);
  RecordProperty("independent_variance", std::to_string(independent));
  RecordProperty("stratified_variance", std::to_string(stratified));
}

TEST(SampleSurfaceDeathTest, InvalidOptionsAreABug) {
  EXPECT_DEATH(SampleSurface(MakeUnitSquare(), {.count = -1}), "count = -1");
}

}  // namespace
}  // namespace scanplan
