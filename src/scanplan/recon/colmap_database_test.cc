#include "scanplan/recon/colmap_database.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sqlite3.h>

#include <cstdlib>
#include <fstream>

namespace scanplan {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

// The tables of COLMAP 3.8's database that scanplan reads (as
// `colmap database_creator` makes them, columns scanplan ignores left out).
constexpr const char* kSchema = R"sql(
CREATE TABLE cameras (camera_id INTEGER PRIMARY KEY AUTOINCREMENT NOT NULL, model INTEGER NOT NULL,
  width INTEGER NOT NULL, height INTEGER NOT NULL, params BLOB, prior_focal_length INTEGER NOT NULL);
CREATE TABLE images (image_id INTEGER PRIMARY KEY AUTOINCREMENT NOT NULL, name TEXT NOT NULL UNIQUE,
  camera_id INTEGER NOT NULL);
CREATE TABLE keypoints (image_id INTEGER PRIMARY KEY NOT NULL, rows INTEGER NOT NULL,
  cols INTEGER NOT NULL, data BLOB);
CREATE TABLE descriptors (image_id INTEGER PRIMARY KEY NOT NULL, rows INTEGER NOT NULL,
  cols INTEGER NOT NULL, data BLOB);
CREATE TABLE matches (pair_id INTEGER PRIMARY KEY NOT NULL, rows INTEGER NOT NULL,
  cols INTEGER NOT NULL, data BLOB);
CREATE TABLE two_view_geometries (pair_id INTEGER PRIMARY KEY NOT NULL, rows INTEGER NOT NULL,
  cols INTEGER NOT NULL, data BLOB, config INTEGER NOT NULL);
)sql";

class ColmapDatabaseTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("scanplan_colmap_db_" +
            std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  void Exec(const fs::path& path, const std::string& sql) {
    sqlite3* db = nullptr;
    ASSERT_EQ(sqlite3_open(path.c_str(), &db), SQLITE_OK);
    char* error = nullptr;
    const int code = sqlite3_exec(db, sql.c_str(), nullptr, nullptr, &error);
    const std::string message = error != nullptr ? error : "";
    sqlite3_free(error);
    sqlite3_close(db);
    ASSERT_EQ(code, SQLITE_OK) << message;
  }
  void InsertCamera(const fs::path& path, int model, int width, int height,
                    const std::vector<double>& params) {
    sqlite3* db = nullptr;
    ASSERT_EQ(sqlite3_open(path.c_str(), &db), SQLITE_OK);
    sqlite3_stmt* statement = nullptr;
    ASSERT_EQ(sqlite3_prepare_v2(db,
                                 "INSERT INTO cameras (model, width, height, params, "
                                 "prior_focal_length) VALUES (?, ?, ?, ?, 1)",
                                 -1, &statement, nullptr),
              SQLITE_OK);
    sqlite3_bind_int(statement, 1, model);
    sqlite3_bind_int(statement, 2, width);
    sqlite3_bind_int(statement, 3, height);
    sqlite3_bind_blob(statement, 4, params.data(), static_cast<int>(params.size() * 8),
                      SQLITE_TRANSIENT);
    EXPECT_EQ(sqlite3_step(statement), SQLITE_DONE);
    sqlite3_finalize(statement);
    sqlite3_close(db);
  }

  // INSERT INTO `table` VALUES (id, rows, cols, blob).
  void InsertBlob(const fs::path& path, const char* table, int id, int rows, int cols,
                  const void* data, int bytes) {
    sqlite3* db = nullptr;
    ASSERT_EQ(sqlite3_open(path.c_str(), &db), SQLITE_OK);
    sqlite3_stmt* statement = nullptr;
    const std::string sql = std::string("INSERT INTO ") + table + " VALUES (?, ?, ?, ?)";
    ASSERT_EQ(sqlite3_prepare_v2(db, sql.c_str(), -1, &statement, nullptr), SQLITE_OK);
    sqlite3_bind_int(statement, 1, id);
    sqlite3_bind_int(statement, 2, rows);
    sqlite3_bind_int(statement, 3, cols);
    sqlite3_bind_blob(statement, 4, data, bytes, SQLITE_TRANSIENT);
    EXPECT_EQ(sqlite3_step(statement), SQLITE_DONE);
    sqlite3_finalize(statement);
    sqlite3_close(db);
  }

  fs::path dir_;
};

TEST_F(ColmapDatabaseTest, PairIdIsColmaps) {
  EXPECT_EQ(ColmapPairId(1, 2), 2147483647ull + 2);
  EXPECT_EQ(ColmapPairId(2, 1), ColmapPairId(1, 2));
  EXPECT_EQ(ColmapImageIdsFromPairId(ColmapPairId(7, 3)), std::make_pair(3u, 7u));
}

TEST_F(ColmapDatabaseTest, MissingFileIsAnEmptyDatabase) {
  const auto contents = ReadColmapDatabase(dir_ / "none.db");
  ASSERT_TRUE(contents.ok()) << contents.status().message();
  EXPECT_TRUE(contents->images.empty());
  EXPECT_TRUE(contents->cameras.empty());
}

TEST_F(ColmapDatabaseTest, ReadsImagesCamerasKeypointsAndPairs) {
  const fs::path path = dir_ / "database.db";
  Exec(path, kSchema);
  InsertCamera(path, 1, 640, 480, {500, 500, 320, 240});
  // Ids deliberately not in name order, as COLMAP's often are.
  Exec(path,
       "INSERT INTO images VALUES (1, 'c.jpg', 1); INSERT INTO images VALUES (2, 'a.jpg', 1);"
       "INSERT INTO images VALUES (3, 'b.jpg', 1);"
       "INSERT INTO keypoints VALUES (1, 120, 6, NULL); INSERT INTO keypoints VALUES (2, 80, 6, "
       "NULL);"
       "INSERT INTO matches VALUES (" +
           std::to_string(ColmapPairId(1, 2)) +
           ", 40, 2, NULL);"
           "INSERT INTO matches VALUES (" +
           std::to_string(ColmapPairId(2, 3)) +
           ", 0, 2, NULL);"
           "INSERT INTO two_view_geometries VALUES (" +
           std::to_string(ColmapPairId(1, 2)) +
           ", 33, 2, NULL, 2);"
           "INSERT INTO two_view_geometries VALUES (" +
           std::to_string(ColmapPairId(2, 3)) + ", 0, 2, NULL, 0);");
  const auto contents = ReadColmapDatabase(path);
  ASSERT_TRUE(contents.ok()) << contents.status().message();
  ASSERT_EQ(contents->cameras.size(), 1u);
  EXPECT_EQ(contents->cameras[0].camera.model, CameraModelId::kPinhole);
  EXPECT_EQ(contents->cameras[0].camera.params, (std::vector<double>{500, 500, 320, 240}));
  ASSERT_EQ(contents->images.size(), 3u);
  const ColmapDatabaseImage* a = contents->FindImage("a.jpg");
  ASSERT_NE(a, nullptr);
  EXPECT_EQ(a->image_id, 2u);
  EXPECT_EQ(a->num_keypoints, 80);
  EXPECT_EQ(contents->FindImage("b.jpg")->num_keypoints, 0);
  EXPECT_EQ(contents->FindImage("zzz.jpg"), nullptr);
  EXPECT_EQ(contents->matched_pairs, (std::set<std::pair<uint32_t, uint32_t>>{{1, 2}, {2, 3}}));
  EXPECT_EQ(contents->verified_pairs, (std::set<std::pair<uint32_t, uint32_t>>{{1, 2}}));
  EXPECT_EQ(contents->num_verified_matches, 33);
}

TEST_F(ColmapDatabaseTest, NotADatabaseIsDataLoss) {
  const fs::path path = dir_ / "text.db";
  std::ofstream(path) << "this is not sqlite, just text that is long enough to have a header\n";
  const auto contents = ReadColmapDatabase(path);
  ASSERT_FALSE(contents.ok());
  EXPECT_EQ(contents.status().code(), StatusCode::kDataLoss);
  EXPECT_THAT(contents.status().message(), HasSubstr("text.db"));
}

TEST_F(ColmapDatabaseTest, SqliteWithoutColmapTablesIsDataLoss) {
  const fs::path path = dir_ / "other.db";
  Exec(path, "CREATE TABLE something (x INTEGER);");
  const auto contents = ReadColmapDatabase(path);
  ASSERT_FALSE(contents.ok());
  EXPECT_EQ(contents.status().code(), StatusCode::kDataLoss);
  EXPECT_THAT(contents.status().message(), HasSubstr("is not a COLMAP database"));
}

TEST_F(ColmapDatabaseTest, CameraWithWrongParameterCountIsDataLoss) {
  const fs::path path = dir_ / "database.db";
  Exec(path, kSchema);
  InsertCamera(path, 1, 640, 480, {500, 320, 240});  // PINHOLE needs 4
  const auto contents = ReadColmapDatabase(path);
  ASSERT_FALSE(contents.ok());
  EXPECT_EQ(contents.status().code(), StatusCode::kDataLoss);
  EXPECT_THAT(contents.status().message(), HasSubstr("camera 1 has 24 bytes of parameters"));
}

TEST_F(ColmapDatabaseTest, ReadsFeaturesInTheOrderAsked) {
  const fs::path path = dir_ / "database.db";
  Exec(path, kSchema);
  // Image 5: 2 keypoints of 6 floats (x, y, affine shape); image 9: 1 of 4.
  const std::vector<float> keypoints5 = {10.5f, 20.5f, 1, 0, 0, 1, 30.25f, 40.75f, 1, 0, 0, 1};
  const std::vector<float> keypoints9 = {7.5f, 8.5f, 2.0f, 0.1f};
  std::vector<uint8_t> descriptors5(2 * 128), descriptors9(128);
  for (int k = 0; k < 256; ++k) descriptors5[k] = static_cast<uint8_t>(k);
  for (int k = 0; k < 128; ++k) descriptors9[k] = static_cast<uint8_t>(255 - k);
  InsertBlob(path, "keypoints", 5, 2, 6, keypoints5.data(), 48);
  InsertBlob(path, "keypoints", 9, 1, 4, keypoints9.data(), 16);
  InsertBlob(path, "descriptors", 5, 2, 128, descriptors5.data(), 256);
  InsertBlob(path, "descriptors", 9, 1, 128, descriptors9.data(), 128);
  const auto features = ReadColmapFeatures(path, {9, 5});
  ASSERT_TRUE(features.ok()) << features.status().message();
  ASSERT_EQ(features->size(), 2u);
  ASSERT_EQ((*features)[0].size(), 1u);
  EXPECT_EQ((*features)[0].keypoints[0], Eigen::Vector2f(7.5f, 8.5f));
  EXPECT_EQ((*features)[0].Descriptor(0)[0], 255);
  ASSERT_EQ((*features)[1].size(), 2u);
  EXPECT_EQ((*features)[1].keypoints[1], Eigen::Vector2f(30.25f, 40.75f));
  EXPECT_EQ((*features)[1].Descriptor(1)[0], 128);
  EXPECT_EQ((*features)[1].Descriptor(1)[127], 255);

  const auto missing = ReadColmapFeatures(path, {5, 11});
  EXPECT_EQ(missing.status().code(), StatusCode::kDataLoss);
  EXPECT_THAT(missing.status().message(), HasSubstr("image 11 has no keypoints row"));
  // Three keypoints but two descriptors.
  const std::vector<float> keypoints12(3 * 2, 1.0f);
  InsertBlob(path, "keypoints", 12, 3, 2, keypoints12.data(), 24);
  InsertBlob(path, "descriptors", 12, 2, 128, descriptors5.data(), 256);
  const auto mismatch = ReadColmapFeatures(path, {12});
  EXPECT_THAT(mismatch.status().message(), HasSubstr("image 12 has 3 keypoints but 2 descriptors"));
  // A blob shorter than its shape.
  InsertBlob(path, "keypoints", 13, 3, 2, keypoints12.data(), 20);
  InsertBlob(path, "descriptors", 13, 3, 128, descriptors5.data(), 256);
  EXPECT_THAT(ReadColmapFeatures(path, {13}).status().message(),
              HasSubstr("image 13: keypoints of 3 x 2 floats in 20 bytes"));
}

TEST_F(ColmapDatabaseTest, ReadsADatabaseColmapCreated) {
  const fs::path path = dir_ / "created.db";
  const std::string command = "QT_QPA_PLATFORM=offscreen colmap database_creator --database_path " +
                              path.string() + " > /dev/null 2>&1";
  if (std::system(command.c_str()) != 0) GTEST_FAIL() << "colmap is not installed";
  const auto contents = ReadColmapDatabase(path);
  ASSERT_TRUE(contents.ok()) << contents.status().message();
  EXPECT_TRUE(contents->images.empty());
}

}  // namespace
}  // namespace scanplan
