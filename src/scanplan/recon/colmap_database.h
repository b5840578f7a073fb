#pragma once
// Read access to a COLMAP 3.8 database (SQLite; COLMAP's src/base/database.cc
// schema): which images it holds under which ids, their cameras, how many
// features each has, and which image pairs were matched. COLMAP writes the
// database; scanplan only reads it, to give known poses the database's image
// ids (they are not in file-name order) and to match only new pairs when a
// flight's photos are added.
#include <Eigen/Core>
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

// One image's SIFT features as COLMAP stored them: keypoint positions in
// full-size pixels (COLMAP's convention: the top-left pixel's centre is
// (0.5, 0.5)) and 128-byte descriptors, row-major, num x 128.
struct ColmapFeatures {
  std::vector<Eigen::Vector2f> keypoints;
  std::vector<uint8_t> descriptors;
  size_t size() const { return keypoints.size(); }
  const uint8_t* Descriptor(size_t i) const { return descriptors.data() + 128 * i; }
};

// The features of `image_ids`, in that order, read in one go. Errors:
// DATA_LOSS naming the file and image when the database cannot be read, an
// image has no keypoints or descriptors row, or their shapes disagree (not
// 2-6 keypoint columns, not 128 descriptor bytes, different row counts).
StatusOr<std::vector<ColmapFeatures>> ReadColmapFeatures(const std::filesystem::path& path,
                                                         const std::vector<uint32_t>& image_ids);

// Reads the database at `path`. A missing file is an empty database (COLMAP
// creates it). Errors: DATA_LOSS naming the file when it is not a COLMAP
// database (not SQLite, or no images/cameras tables) or a camera row is
// malformed.
StatusOr<ColmapDatabaseContents> ReadColmapDatabase(const std::filesystem::path& path);

}  // namespace scanplan
