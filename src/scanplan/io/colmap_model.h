#pragma once

// COLMAP sparse reconstructions ("models"): cameras, images with their 2D
// feature points, and 3D points with their tracks, read from and written to
// the folder layout COLMAP uses (cameras.{txt,bin}, images.{txt,bin},
// points3D.{txt,bin}).
//
// Formats are COLMAP 3.8's (src/base/reconstruction.cc, Read/Write*Text and
// Read/Write*Binary), checked against files that `colmap model_converter`
// wrote (tests/data/colmap/):
//
//   TXT  '#' comment lines (skipped on reading; COLMAP's header with counts
//        and means on writing), one line per camera / point, two lines per
//        image (the pose line, then the POINTS2D line, which may be empty).
//        Fields are separated by single spaces; doubles are written with 17
//        significant digits (printf "%.17g"), so they round-trip exactly; an
//        invalid POINT3D_ID is written as -1.
//   BIN  little-endian, no padding:
//        cameras.bin   uint64 count, then per camera: uint32 camera_id,
//                      int32 model_id, uint64 width, uint64 height,
//                      double params[num_params(model)]
//        images.bin    uint64 count, then per image: uint32 image_id,
//                      double qw qx qy qz, double tx ty tz, uint32 camera_id,
//                      name (NUL terminated), uint64 num_points2D, then per
//                      point: double x y, uint64 point3D_id (2^64-1 = none)
//        points3D.bin  uint64 count, then per point: uint64 point3D_id,
//                      double x y z, uint8 r g b, double error,
//                      uint64 track_length, then per element: uint32
//                      image_id, uint32 point2D_idx
//
// Records keep the order of the file, so reading a COLMAP-written file and
// writing it back in the same format reproduces it byte for byte, and
// TXT -> model -> BIN reproduces COLMAP's own BIN of that model. (COLMAP
// itself writes records in hash-map order, which changes from one
// conversion to the next.)
//
// Values are kept exactly as stored: unlike COLMAP, reading does not
// renormalise quaternions (that would change their last bits and break the
// byte-exact round trips); normalise `cam_from_world.rotation` where exact
// unit length matters.
//
// Frames and units: `cam_from_world` maps world points into the camera frame
// (x right, y down, z forward, COLMAP's convention); points2D are pixels with
// (0, 0) at the top-left corner of the image; point errors are the mean
// reprojection error in pixels COLMAP stores. Everything here is plain data:
// thread-safe to read, not to mutate concurrently. The functions touch only
// the files named.

#include <Eigen/Core>
#include <array>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

#include "scanplan/geometry/camera.h"
#include "scanplan/geometry/transform.h"
#include "scanplan/util/status.h"

namespace scanplan {

// The point3D id of a 2D point that observes no 3D point (COLMAP's
// kInvalidPoint3DId; -1 in images.txt).
inline constexpr uint64_t kInvalidPoint3dId = std::numeric_limits<uint64_t>::max();

// A 2D feature point of an image.
struct ColmapPoint2D {
  Eigen::Vector2d xy = Eigen::Vector2d::Zero();  // pixels, (0, 0) = top-left image corner
  uint64_t point3d_id = kInvalidPoint3dId;       // the 3D point it observes, or none

  bool HasPoint3d() const { return point3d_id != kInvalidPoint3dId; }
};

// A registered image: its pose, camera and 2D points.
struct ColmapImage {
  uint32_t image_id = 0;
  std::string name;  // path relative to the image folder, e.g. "flight1/DJI_0001.JPG"
  uint32_t camera_id = 0;
  Rigid3d cam_from_world;  // unit quaternion + translation (world units, usually metres)
  std::vector<ColmapPoint2D> points2d;  // index = COLMAP's point2D_idx
};

// One observation of a 3D point: the point2d_idx-th 2D point of an image.
struct ColmapTrackElement {
  uint32_t image_id = 0;
  uint32_t point2d_idx = 0;

  friend bool operator==(const ColmapTrackElement&, const ColmapTrackElement&) = default;
};

// A triangulated 3D point with its observations.
struct ColmapPoint3d {
  uint64_t point3d_id = 0;
  Eigen::Vector3d xyz = Eigen::Vector3d::Zero();  // world frame
  std::array<uint8_t, 3> rgb = {0, 0, 0};
  double error = 0.0;  // mean reprojection error, pixels (COLMAP writes -1 when not computed)
  std::vector<ColmapTrackElement> track;
};

// Records in insertion (= file) order with lookup by id: a vector of
// (id, record) pairs plus a hash index. Iterating yields `std::pair<Id,
// Record>`, so `for (const auto& [id, record] : records)` works. Lookups are
// O(1) on average; Add is amortised O(1).
//
// Mutable iteration and FindMutable() may change records but must not change
// the key (`.first`); the id fields inside ColmapImage / ColmapPoint3d must
// stay equal to the key (ColmapModel::Validate() checks that).
template <typename Id, typename Record>
class ColmapRecords {
 public:
  using value_type = std::pair<Id, Record>;
  using iterator = typename std::vector<value_type>::iterator;
  using const_iterator = typename std::vector<value_type>::const_iterator;

  static constexpr size_t kNotFound = std::numeric_limits<size_t>::max();

  const_iterator begin() const { return records_.begin(); }
  const_iterator end() const { return records_.end(); }
  iterator begin() { return records_.begin(); }
  iterator end() { return records_.end(); }
  size_t size() const { return records_.size(); }
  bool empty() const { return records_.empty(); }
  // The index-th record in order; index < size() (aborts otherwise).
  const value_type& at(size_t index) const {
    SCANPLAN_CHECK(index < records_.size()) << "index " << index << " of " << records_.size();
    return records_[index];
  }

  // Position of `id` in the order, or kNotFound.
  size_t IndexOf(Id id) const {
    const auto it = index_.find(id);
    return it == index_.end() ? kNotFound : it->second;
  }
  bool Contains(Id id) const { return index_.count(id) != 0; }
  // The record with `id`, or nullptr.
  const Record* Find(Id id) const {
    const size_t index = IndexOf(id);
    return index == kNotFound ? nullptr : &records_[index].second;
  }
  Record* FindMutable(Id id) {
    const size_t index = IndexOf(id);
    return index == kNotFound ? nullptr : &records_[index].second;
  }

  // Appends (id, record). Returns false, and changes nothing, when `id` is
  // already present.
  [[nodiscard]] bool Add(Id id, Record record) {
    if (!index_.emplace(id, records_.size()).second) return false;
    records_.emplace_back(id, std::move(record));
    return true;
  }
  void Reserve(size_t n) {
    records_.reserve(n);
    index_.reserve(n);
  }
  void Clear() {
    records_.clear();
    index_.clear();
  }

 private:
  std::vector<value_type> records_;
  std::unordered_map<Id, size_t> index_;
};

using ColmapCameras = ColmapRecords<uint32_t, Camera>;
using ColmapImages = ColmapRecords<uint32_t, ColmapImage>;
using ColmapPoints3d = ColmapRecords<uint64_t, ColmapPoint3d>;

// A COLMAP sparse model. Every image in it counts as registered (COLMAP
// writes only registered images).
struct ColmapModel {
  ColmapCameras cameras;
  ColmapImages images;
  ColmapPoints3d points3d;

  // Lookup by id; nullptr when absent.
  const Camera* FindCamera(uint32_t camera_id) const { return cameras.Find(camera_id); }
  const ColmapImage* FindImage(uint32_t image_id) const { return images.Find(image_id); }
  const ColmapPoint3d* FindPoint3d(uint64_t point3d_id) const { return points3d.Find(point3d_id); }
  Camera* FindCamera(uint32_t camera_id) { return cameras.FindMutable(camera_id); }
  ColmapImage* FindImage(uint32_t image_id) { return images.FindMutable(image_id); }
  ColmapPoint3d* FindPoint3d(uint64_t point3d_id) { return points3d.FindMutable(point3d_id); }

  // Appends a record. InvalidArgument when its id is already present (the
  // model is then unchanged). Nothing else is checked here: Validate() does.
  Status AddCamera(uint32_t camera_id, Camera camera);
  Status AddImage(ColmapImage image);
  Status AddPoint3d(ColmapPoint3d point);
  // AddPoint3d, and also points every 2D point of the track at the new point
  // (sets its point3d_id), the usual way to build a model by hand: add the
  // images with unassigned points2d, then the points. InvalidArgument, and
  // the model unchanged, when the id is taken, a track element names an
  // image that is absent or a point2d_idx out of range, or a 2D point
  // already observes another 3D point.
  Status AddPoint3dWithTrack(ColmapPoint3d point);

  // Number of 2D points that observe a 3D point, over all images (COLMAP's
  // ComputeNumObservations). In a valid model this equals the sum of the
  // track lengths.
  size_t NumObservations() const;
  // NumObservations() / number of points; 0 when there are no points.
  double MeanTrackLength() const;
  // NumObservations() / number of images; 0 when there are no images.
  double MeanObservationsPerImage() const;
  // Mean of the points' `error`, pixels; 0 when there are no points.
  double MeanReprojectionError() const;

  // Checks that the model is self-consistent, as COLMAP assumes: each
  // camera valid (Camera::Validate); record keys equal the ids inside the
  // records; each image's camera exists; poses finite with unit quaternions
  // (|q| within 1e-3 of 1); 2D points finite; a 2D point's point3d_id, when
  // set, names an existing point whose track lists that 2D point; point ids
  // are not kInvalidPoint3dId; point coordinates and errors finite; each
  // track element names an existing image and a point2d_idx within it whose
  // point3d_id points back, and appears once. Tracks may be empty.
  // InvalidArgument naming the camera / image / point id and what is wrong.
  // O(cameras + images + 2D points + observations).
  Status Validate() const;
};

enum class ColmapFormat { kText, kBinary };

// True when `dir` is a folder holding cameras, images and points3D files of
// one format (all three .bin or all three .txt). Never fails: false for
// missing or unreadable paths.
bool IsColmapModelDir(const std::filesystem::path& dir);

// Reads the model in `dir`: BIN when all three .bin files are there (they
// are preferred when both formats are), else TXT. Calls Validate() on the
// result. Errors:
//   NotFound         the folder does not exist, or holds neither complete
//                    set (the message names the missing files);
//   InvalidArgument  `dir` is not a folder, or Validate() fails;
//   FailedPrecondition  a file cannot be read;
//   DataLoss         a file is malformed: file:line for TXT, file, record
//                    index and byte offset for BIN, and what was expected.
StatusOr<ColmapModel> ReadColmapModel(const std::filesystem::path& dir);
// As ReadColmapModel, for one format. TXT accepts '\r\n' line ends, runs of
// spaces or tabs between fields and comment lines anywhere except between
// an image line and its POINTS2D line; unknown camera models (including
// COLMAP models scanplan does not support, such as FULL_OPENCV),
// non-numeric or non-finite values, wrong field counts, duplicate ids and a
// missing POINTS2D line are DataLoss. BIN rejects truncated files, counts
// larger than the rest of the file could hold (checked before allocating),
// unknown model ids, sizes beyond int, names without their NUL and trailing
// bytes after the last record. Both formats check cameras with
// Camera::Create (a zero focal length is DataLoss naming the line or
// record). Peak memory is the model plus its largest file. Reentrant: no
// shared state.
StatusOr<ColmapModel> ReadColmapModelText(const std::filesystem::path& dir);
StatusOr<ColmapModel> ReadColmapModelBinary(const std::filesystem::path& dir);

// Writes the three files of `format` into `dir`, creating the folder (and
// its parents) when needed, each file atomically (written in 1 MiB chunks
// to a temporary file in `dir`, then renamed over the target). Files of the
// other format in `dir` are left alone (ReadColmapModel would then prefer
// the .bin ones). Errors:
//   InvalidArgument  the model fails Validate() (its message); a TXT image
//                    name is empty or holds whitespace (COLMAP's text reader
//                    splits on spaces; write BIN); a name holds a NUL byte;
//                    `dir` is an existing file;
//   FailedPrecondition  `dir` cannot be created, or a file cannot be
//                    written or renamed (temporary files are removed; no
//                    target is partly written, though an earlier of the
//                    three may already be replaced when a later rename
//                    fails).
// Peak memory is the model plus 1 MiB. Not safe to run concurrently with
// another write to the same folder.
Status WriteColmapModel(const ColmapModel& model, const std::filesystem::path& dir,
                        ColmapFormat format);

// The positions of a model's 3D points seen in at least min_track_length
// photos (0: all), in the model's order.
std::vector<Eigen::Vector3d> ModelPointPositions(const ColmapModel& model,
                                                 int min_track_length = 0);

}  // namespace scanplan
