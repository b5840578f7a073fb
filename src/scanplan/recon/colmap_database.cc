#include "scanplan/recon/colmap_database.h"

#include <fmt/format.h>
#include <sqlite3.h>

#include <algorithm>
#include <cstring>
#include <map>
#include <memory>

namespace scanplan {
namespace {

namespace fs = std::filesystem;

constexpr uint64_t kMaxNumImages = 2147483647;  // COLMAP's pair-id base

struct SqliteCloser {
  void operator()(sqlite3* db) const { sqlite3_close(db); }
};
struct StatementFinalizer {
  void operator()(sqlite3_stmt* statement) const { sqlite3_finalize(statement); }
};
using Database = std::unique_ptr<sqlite3, SqliteCloser>;
using Statement = std::unique_ptr<sqlite3_stmt, StatementFinalizer>;

// Runs `sql` and calls `row` for each result row.
template <typename RowFn>
Status ForEachRow(sqlite3* db, const fs::path& path, const char* sql, RowFn&& row) {
  sqlite3_stmt* raw = nullptr;
  if (sqlite3_prepare_v2(db, sql, -1, &raw, nullptr) != SQLITE_OK) {
    return DataLossError(fmt::format("{}: is not a COLMAP database ({}: {})", path.string(), sql,
                                     sqlite3_errmsg(db)));
  }
  Statement statement(raw);
  while (true) {
    const int code = sqlite3_step(statement.get());
    if (code == SQLITE_DONE) return OkStatus();
    if (code != SQLITE_ROW) {
      return DataLossError(
          fmt::format("{}: reading failed ({}: {})", path.string(), sql, sqlite3_errmsg(db)));
    }
    RETURN_IF_ERROR(row(statement.get()));
  }
}

// Opens `path` read-only, waiting up to 5 s for a writer's lock.
StatusOr<Database> OpenReadOnly(const fs::path& path) {
  sqlite3* raw = nullptr;
  if (sqlite3_open_v2(path.c_str(), &raw, SQLITE_OPEN_READONLY, nullptr) != SQLITE_OK) {
    Database closer(raw);
    return DataLossError(fmt::format("{}: cannot open as an SQLite database: {}", path.string(),
                                     raw != nullptr ? sqlite3_errmsg(raw) : "out of memory"));
  }
  Database db(raw);
  sqlite3_busy_timeout(db.get(), 5000);
  return db;
}

// The rows of a features table (keypoints or descriptors: image_id, rows,
// cols, data) of the images in `slot`, passed to `read` as (slot, rows, cols,
// bytes, blob).
template <typename ReadFn>
Status ForEachFeatureRow(sqlite3* db, const fs::path& path, const char* sql,
                         const std::map<uint32_t, size_t>& slot, ReadFn&& read) {
  return ForEachRow(db, path, sql, [&](sqlite3_stmt* row) -> Status {
    const auto id = static_cast<uint32_t>(sqlite3_column_int64(row, 0));
    const auto it = slot.find(id);
    if (it == slot.end()) return OkStatus();
    return read(id, it->second, sqlite3_column_int(row, 1), sqlite3_column_int(row, 2),
                sqlite3_column_bytes(row, 3),
                static_cast<const unsigned char*>(sqlite3_column_blob(row, 3)));
  });
}

}  // namespace

uint64_t ColmapPairId(uint32_t image_id1, uint32_t image_id2) {
  const uint64_t a = std::min(image_id1, image_id2);
  const uint64_t b = std::max(image_id1, image_id2);
  return a * kMaxNumImages + b;
}

std::pair<uint32_t, uint32_t> ColmapImageIdsFromPairId(uint64_t pair_id) {
  return {static_cast<uint32_t>(pair_id / kMaxNumImages),
          static_cast<uint32_t>(pair_id % kMaxNumImages)};
}

const ColmapDatabaseImage* ColmapDatabaseContents::FindImage(const std::string& name) const {
  for (const ColmapDatabaseImage& image : images) {
    if (image.name == name) return &image;
  }
  return nullptr;
}

StatusOr<ColmapDatabaseContents> ReadColmapDatabase(const fs::path& path) {
  ColmapDatabaseContents contents;
  std::error_code error;
  if (!fs::exists(path, error)) return contents;
  ASSIGN_OR_RETURN(const Database db, OpenReadOnly(path));

  RETURN_IF_ERROR(ForEachRow(
      db.get(), path,
      "SELECT camera_id, model, width, height, params, prior_focal_length "
      "FROM cameras ORDER BY camera_id",
      [&](sqlite3_stmt* row) -> Status {
        const auto camera_id = static_cast<uint32_t>(sqlite3_column_int64(row, 0));
        const int model_id = sqlite3_column_int(row, 1);
        const CameraModelId model = CameraModelFromId(model_id);
        if (model == CameraModelId::kInvalid) {
          return DataLossError(fmt::format(
              "{}: camera {} has model id {}, which scanplan does not support (SIMPLE_PINHOLE, "
              "PINHOLE, SIMPLE_RADIAL, RADIAL, OPENCV)",
              path.string(), camera_id, model_id));
        }
        const int bytes = sqlite3_column_bytes(row, 4);
        const auto* blob = static_cast<const unsigned char*>(sqlite3_column_blob(row, 4));
        const int num_params = CameraModelNumParams(model);
        if (bytes != num_params * static_cast<int>(sizeof(double)) || blob == nullptr) {
          return DataLossError(fmt::format("{}: camera {} has {} bytes of parameters, expected {}",
                                           path.string(), camera_id, bytes,
                                           num_params * sizeof(double)));
        }
        std::vector<double> params(num_params);
        std::memcpy(params.data(), blob, bytes);
        StatusOr<Camera> camera = Camera::Create(model, sqlite3_column_int(row, 2),
                                                 sqlite3_column_int(row, 3), std::move(params));
        if (!camera.ok()) {
          return DataLossError(fmt::format("{}: camera {}: {}", path.string(), camera_id,
                                           camera.status().message()));
        }
        contents.cameras.push_back({.camera_id = camera_id,
                                    .camera = *std::move(camera),
                                    .prior_focal_length = sqlite3_column_int(row, 5) != 0});
        return OkStatus();
      }));

  RETURN_IF_ERROR(ForEachRow(
      db.get(), path,
      "SELECT images.image_id, images.name, images.camera_id, IFNULL(keypoints.rows, 0) "
      "FROM images LEFT JOIN keypoints ON images.image_id = keypoints.image_id "
      "ORDER BY images.image_id",
      [&](sqlite3_stmt* row) -> Status {
        const auto* name = reinterpret_cast<const char*>(sqlite3_column_text(row, 1));
        contents.images.push_back({.image_id = static_cast<uint32_t>(sqlite3_column_int64(row, 0)),
                                   .name = name != nullptr ? name : "",
                                   .camera_id = static_cast<uint32_t>(sqlite3_column_int64(row, 2)),
                                   .num_keypoints = sqlite3_column_int(row, 3)});
        return OkStatus();
      }));

  RETURN_IF_ERROR(
      ForEachRow(db.get(), path, "SELECT pair_id FROM matches", [&](sqlite3_stmt* row) -> Status {
        contents.matched_pairs.insert(
            ColmapImageIdsFromPairId(static_cast<uint64_t>(sqlite3_column_int64(row, 0))));
        return OkStatus();
      }));
  RETURN_IF_ERROR(ForEachRow(
      db.get(), path, "SELECT pair_id, rows FROM two_view_geometries WHERE rows > 0",
      [&](sqlite3_stmt* row) -> Status {
        contents.verified_pairs.insert(
            ColmapImageIdsFromPairId(static_cast<uint64_t>(sqlite3_column_int64(row, 0))));
        contents.num_verified_matches += sqlite3_column_int64(row, 1);
        return OkStatus();
      }));
  return contents;
}

StatusOr<std::vector<ColmapFeatures>> ReadColmapFeatures(const fs::path& path,
                                                         const std::vector<uint32_t>& image_ids) {
  ASSIGN_OR_RETURN(const Database db, OpenReadOnly(path));
  std::map<uint32_t, size_t> slot;
  for (size_t i = 0; i < image_ids.size(); ++i) slot.emplace(image_ids[i], i);
  std::vector<ColmapFeatures> features(image_ids.size());
  std::vector<char> has_keypoints(image_ids.size(), 0), has_descriptors(image_ids.size(), 0);
  RETURN_IF_ERROR(ForEachFeatureRow(
      db.get(), path, "SELECT image_id, rows, cols, data FROM keypoints", slot,
      [&](uint32_t id, size_t i, int rows, int cols, int bytes, const unsigned char* blob) {
        if (rows < 0 || cols < 2 || cols > 6 ||
            static_cast<int64_t>(bytes) !=
                static_cast<int64_t>(rows) * cols * static_cast<int64_t>(sizeof(float)) ||
            (rows > 0 && blob == nullptr)) {
          return DataLossError(fmt::format("{}: image {}: keypoints of {} x {} floats in {} bytes",
                                           path.string(), id, rows, cols, bytes));
        }
        features[i].keypoints.resize(rows);
        for (int r = 0; r < rows; ++r) {
          float xy[2];
          std::memcpy(xy, blob + static_cast<size_t>(r) * cols * sizeof(float), sizeof(xy));
          features[i].keypoints[r] = Eigen::Vector2f(xy[0], xy[1]);
        }
        has_keypoints[i] = 1;
        return OkStatus();
      }));
  RETURN_IF_ERROR(ForEachFeatureRow(
      db.get(), path, "SELECT image_id, rows, cols, data FROM descriptors", slot,
      [&](uint32_t id, size_t i, int rows, int cols, int bytes, const unsigned char* blob) {
        if (rows < 0 || cols != 128 || static_cast<int64_t>(bytes) != int64_t{128} * rows ||
            (rows > 0 && blob == nullptr)) {
          return DataLossError(fmt::format("{}: image {}: descriptors of {} x {} bytes in {}",
                                           path.string(), id, rows, cols, bytes));
        }
        features[i].descriptors.assign(blob, blob + bytes);
        has_descriptors[i] = 1;
        return OkStatus();
      }));
  for (size_t i = 0; i < image_ids.size(); ++i) {
    if (has_keypoints[i] == 0 || has_descriptors[i] == 0) {
      return DataLossError(fmt::format("{}: image {} has no {} row", path.string(), image_ids[i],
                                       has_keypoints[i] == 0 ? "keypoints" : "descriptors"));
    }
    if (features[i].descriptors.size() != 128 * features[i].keypoints.size()) {
      return DataLossError(fmt::format("{}: image {} has {} keypoints but {} descriptors",
                                       path.string(), image_ids[i], features[i].keypoints.size(),
                                       features[i].descriptors.size() / 128));
    }
  }
  return features;
}

}  // namespace scanplan
