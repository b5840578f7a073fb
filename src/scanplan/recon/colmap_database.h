#pragma once
// Read access to a COLMAP 3.8 database (SQLite; COLMAP's src/base/database.cc
// schema): which images it holds under which ids, their cameras, how many
// features each has, and which image pairs were matched. COLMAP writes the
// database; scanplan only reads it, to give known poses the database's image
// ids (they are not in file-name order) and to match only new pairs when a
// flight's photos are added.
#include <cstdint>
#include <filesystem>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "scanplan/geometry/camera.h"
#include "scanplan/util/status.h"

namespace scanplan {

struct ColmapDatabaseImage {
  uint32_t image_id = 0;
  std::string name;  // relative to the image folder
  uint32_t camera_id = 0;
  int num_keypoints = 0;  // 0 when features were not extracted
};

struct ColmapDatabaseCamera {
  uint32_t camera_id = 0;
  Camera camera;
  bool prior_focal_length = false;
};

// COLMAP's pair id of two image ids (order does not matter):
// min * 2147483647 + max.
uint64_t ColmapPairId(uint32_t image_id1, uint32_t image_id2);
std::pair<uint32_t, uint32_t> ColmapImageIdsFromPairId(uint64_t pair_id);

// A snapshot of a database's contents, read in one go (the database is
// closed again: COLMAP may write it next).
struct ColmapDatabaseContents {
  std::vector<ColmapDatabaseImage> images;                 // by image id
  std::vector<ColmapDatabaseCamera> cameras;               // by camera id
  std::set<std::pair<uint32_t, uint32_t>> matched_pairs;   // (id1 < id2) with a matches row
  std::set<std::pair<uint32_t, uint32_t>> verified_pairs;  // with >= 1 geometrically verified match
  int64_t num_verified_matches = 0;                        // inlier matches over all verified pairs

  const ColmapDatabaseImage* FindImage(const std::string& name) const;
};

// Reads the database at `path`. A missing file is an empty database (COLMAP
// creates it). Errors: DATA_LOSS naming the file when it is not a COLMAP
// database (not SQLite, or no images/cameras tables) or a camera row is
// malformed.
StatusOr<ColmapDatabaseContents> ReadColmapDatabase(const std::filesystem::path& path);

}  // namespace scanplan
