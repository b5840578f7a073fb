#include "scanplan/recon/guided_matching.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <random>
#include <sstream>

namespace scanplan {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

// PINHOLE 640 x 480, f = 500. Camera A at the origin, B 2 m to its right
// (x), both looking along +z with the world's axes: epipolar lines are
// image rows, and a point at depth z appears 2 * 500 / z pixels further
// left in B than in A.
Camera TestCamera() {
  return Camera::Create(CameraModelId::kPinhole, 640, 480, {500, 500, 320, 240}).value();
}
Rigid3d PoseA() { return Rigid3d{}; }
Rigid3d PoseB() {
  Rigid3d pose;
  pose.translation = Eigen::Vector3d(-2, 0, 0);  // centre (2, 0, 0)
  return pose;
}

// `n` points 8-12 m in front, seen by both; random descriptors per point
// (bytes up to 160: no real SIFT bin reaches 255, and the matcher ignores
// one that does; angles between two of them are about 0.7 rad, near
// max_distance), and
// in B the same descriptor with +-3 of noise, B's features shuffled.
// truth[i] = B's index of A's feature i.
struct Pair {
  ColmapFeatures a, b;
  std::vector<int> truth;
  std::vector<Eigen::Vector3d> points;
};

Pair MakePair(int n, uint32_t seed = 7) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> x(-2, 3), y(-2.5, 2.5), z(8, 12);
  std::uniform_int_distribution<int> byte(0, 160), noise(-3, 3);
  const Camera camera = TestCamera();
  Pair pair;
  std::vector<int> order(n);
  for (int i = 0; i < n; ++i) order[i] = i;
  std::shuffle(order.begin(), order.end(), rng);
  pair.b.keypoints.resize(n);
  pair.b.descriptors.resize(128 * n);
  pair.truth.resize(n);
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d p(x(rng), y(rng), z(rng));
    pair.points.push_back(p);
    pair.a.keypoints.push_back(camera.ImgFromCam(PoseA() * p).cast<float>());
    std::vector<uint8_t> d(128);
    for (uint8_t& v : d) v = static_cast<uint8_t>(byte(rng));
    pair.a.descriptors.insert(pair.a.descriptors.end(), d.begin(), d.end());
    const int j = order[i];
    pair.truth[i] = j;
    pair.b.keypoints[j] = camera.ImgFromCam(PoseB() * p).cast<float>();
    for (int k = 0; k < 128; ++k) {
      pair.b.descriptors[128 * j + k] = static_cast<uint8_t>(std::clamp(d[k] + noise(rng), 0, 163));
    }
  }
  return pair;
}

// Appends to B a feature at `pixel` with A's feature i's exact descriptor.
void AddLookAlike(Pair& pair, int i, const Eigen::Vector2f& pixel) {
  pair.b.keypoints.push_back(pixel);
  pair.b.descriptors.insert(pair.b.descriptors.end(), pair.a.Descriptor(i),
                            pair.a.Descriptor(i) + 128);
}

std::vector<std::pair<int, int>> Match(const Pair& pair,
                                       const GuidedMatchingOptions& options = {}) {
  return MatchGuided({.features = &pair.a, .camera = TestCamera(), .cam_from_world = PoseA()},
                     {.features = &pair.b, .camera = TestCamera(), .cam_from_world = PoseB()},
                     options);
}

bool Has(const std::vector<std::pair<int, int>>& matches, int i, int j) {
  return std::find(matches.begin(), matches.end(), std::make_pair(i, j)) != matches.end();
}

TEST(GuidedMatchingOptionsTest, DefaultsAreValidAndBadFieldsNamed) {
  EXPECT_TRUE(GuidedMatchingOptions{}.Check().ok());
  EXPECT_THAT(GuidedMatchingOptions{.max_epipolar_px = 0}.Check().message(),
              HasSubstr("GuidedMatchingOptions::max_epipolar_px = 0"));
  EXPECT_THAT(GuidedMatchingOptions{.max_depth_m = -1}.Check().message(),
              HasSubstr("GuidedMatchingOptions::max_depth_m = -1"));
  EXPECT_THAT(GuidedMatchingOptions{.max_ratio = 1.5}.Check().message(),
              HasSubstr("GuidedMatchingOptions::max_ratio = 1.5"));
  EXPECT_THAT(GuidedMatchingOptions{.max_distance = 4}.Check().message(),
              HasSubstr("GuidedMatchingOptions::max_distance = 4"));
}

TEST(GuidedMatchingTest, FindsEveryTrueMatchAndNothingElse) {
  const Pair pair = MakePair(300);
  const std::vector<std::pair<int, int>> matches = Match(pair);
  ASSERT_EQ(matches.size(), 300u);
  for (int i = 0; i < 300; ++i) EXPECT_EQ(matches[i], std::make_pair(i, pair.truth[i]));
  // Deterministic.
  EXPECT_EQ(Match(pair), matches);
}

TEST(GuidedMatchingTest, ALookAlikeOffTheEpipolarLineDoesNotConfuseIt) {
  // B also holds an exact copy of feature 5's descriptor (noise-free, so a
  // closer descriptor than its true match), 60 px below the true match.
  // Unguided (a band the size of the image), feature 5 is matched to the
  // copy; guided, the copy is off the line and feature 5 gets its match.
  Pair pair = MakePair(100);
  const Eigen::Vector2f true_pixel = pair.b.keypoints[pair.truth[5]];
  AddLookAlike(pair, 5, true_pixel + Eigen::Vector2f(0, 60));
  const std::vector<std::pair<int, int>> guided = Match(pair);
  EXPECT_TRUE(Has(guided, 5, pair.truth[5]));
  EXPECT_FALSE(Has(guided, 5, 100));
  const std::vector<std::pair<int, int>> unguided =
      Match(pair, GuidedMatchingOptions{.max_epipolar_px = 1e6, .max_depth_m = 1e9});
  EXPECT_TRUE(Has(unguided, 5, 100));
  EXPECT_FALSE(Has(unguided, 5, pair.truth[5]));
}

TEST(GuidedMatchingTest, LookAlikesOnTheLineAtImpossibleDepthsAreIgnored) {
  // On feature 7's epipolar line (its row in B), two exact copies: 30 px to
  // the right of its pixel in A (behind both cameras: a point in front
  // moves left) and 0.5 px to its left (2 * 500 / 0.5 = 2,000 m away, past
  // max_depth_m). Neither is a candidate, so feature 7 keeps its match.
  Pair pair = MakePair(100);
  const Eigen::Vector2f in_a = pair.a.keypoints[7];
  AddLookAlike(pair, 7, in_a + Eigen::Vector2f(30, 0));
  AddLookAlike(pair, 7, in_a - Eigen::Vector2f(0.5f, 0));
  EXPECT_TRUE(Has(Match(pair), 7, pair.truth[7]));
  // With no depth limit the far copy is a candidate as good as the truth.
  EXPECT_FALSE(Has(Match(pair, GuidedMatchingOptions{.max_depth_m = 1e9}), 7, pair.truth[7]));
}

TEST(GuidedMatchingTest, EmptyDescriptorsMatchNothing) {
  // COLMAP 3.8 leaves the descriptor of a keypoint on a photo's last rows
  // unset and writes it, from run to run, as all zeros, as 255 and zeros, or
  // as 255 and a hundred small bytes (found in two castle runs). Features
  // 3, 4 and 5 and their true matches get one form each: a perfect pair by
  // the descriptor, yet none is matched.
  Pair pair = MakePair(50);
  for (const int i : {3, 4, 5}) {
    uint8_t* in_a = pair.a.descriptors.data() + 128 * i;
    uint8_t* in_b = pair.b.descriptors.data() + 128 * pair.truth[i];
    std::fill(in_a, in_a + 128, 0);
    std::fill(in_b, in_b + 128, 0);
    if (i == 3) in_a[0] = in_b[0] = 255;
    if (i == 5) {
      in_a[0] = in_b[0] = 255;
      for (int k = 1; k < 110; ++k) in_a[k] = in_b[k] = static_cast<uint8_t>(2 + k % 9);
    }
  }
  const std::vector<std::pair<int, int>> matches = Match(pair);
  EXPECT_EQ(matches.size(), 47u);
  EXPECT_FALSE(Has(matches, 3, pair.truth[3]));
  EXPECT_FALSE(Has(matches, 4, pair.truth[4]));
  EXPECT_FALSE(Has(matches, 5, pair.truth[5]));
  EXPECT_TRUE(Has(matches, 6, pair.truth[6]));
}

// COLMAP's unset descriptors also come as a hundred small bytes, like a
// real one, but only on a photo's last rows: keypoints within 6 rows of A's
// bottom edge (here A's photo ends just below its lowest feature) are not
// matched, the rest are.
TEST(GuidedMatchingTest, KeypointsOnThePhotosLastRowsMatchNothing) {
  const Pair pair = MakePair(50);
  float lowest = 0.0f;
  for (const Eigen::Vector2f& k : pair.a.keypoints) lowest = std::max(lowest, k.y());
  Camera short_photo = TestCamera();
  short_photo.height = static_cast<int>(std::ceil(lowest)) + 2;
  int in_last_rows = 0;
  for (const Eigen::Vector2f& k : pair.a.keypoints) in_last_rows += k.y() >= short_photo.height - 6;
  ASSERT_GE(in_last_rows, 1);
  const std::vector<std::pair<int, int>> matches =
      MatchGuided({.features = &pair.a, .camera = short_photo, .cam_from_world = PoseA()},
                  {.features = &pair.b, .camera = TestCamera(), .cam_from_world = PoseB()});
  EXPECT_EQ(matches.size(), static_cast<size_t>(50 - in_last_rows));
  for (int i = 0; i < 50; ++i) {
    EXPECT_EQ(Has(matches, i, pair.truth[i]), pair.a.keypoints[i].y() < short_photo.height - 6)
        << i;
  }
}

TEST(GuidedMatchingTest, CamerasAtOneCentreGiveNoMatches) {
  const Pair pair = MakePair(20);
  EXPECT_TRUE(MatchGuided({.features = &pair.a, .camera = TestCamera(), .cam_from_world = PoseA()},
                          {.features = &pair.a, .camera = TestCamera(), .cam_from_world = PoseA()})
                  .empty());
}

TEST(GuidedMatchingTest, WritesColmapsRawMatchesText) {
  const fs::path dir = fs::temp_directory_path() / "scanplan_guided_matching_test";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path path = dir / "matches.txt";
  ASSERT_TRUE(WriteMatchesText({{.name1 = "a.jpg", .name2 = "b.jpg", .matches = {{0, 3}, {2, 1}}},
                                {.name1 = "a.jpg", .name2 = "c.jpg", .matches = {}}},
                               path)
                  .ok());
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  EXPECT_EQ(text.str(), "a.jpg b.jpg\n0 3\n2 1\n\na.jpg c.jpg\n\n");
  const Status bad = WriteMatchesText({{.name1 = "a b.jpg", .name2 = "c.jpg"}}, path);
  EXPECT_EQ(bad.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(bad.message(), HasSubstr("pair 0: image name \"a b.jpg\""));
  fs::remove_all(dir);
}

}  // namespace
}  // namespace scanplan
