#include "scanplan/io/colmap_model.h"

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <bit>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <fstream>
#include <functional>
#include <memory>
#include <optional>
#include <string_view>
#include <system_error>
#include <type_traits>

namespace scanplan {
namespace fs = std::filesystem;
namespace {

constexpr std::string_view kCamerasName = "cameras";
constexpr std::string_view kImagesName = "images";
constexpr std::string_view kPoints3dName = "points3D";

// Names of all COLMAP 3.8 camera models by id, to tell "a COLMAP model
// scanplan does not support" from "not a camera model at all".
constexpr std::array<std::string_view, 11> kColmapModelNames = {"SIMPLE_PINHOLE",
                                                                "PINHOLE",
                                                                "SIMPLE_RADIAL",
                                                                "RADIAL",
                                                                "OPENCV",
                                                                "OPENCV_FISHEYE",
                                                                "FULL_OPENCV",
                                                                "FOV",
                                                                "SIMPLE_RADIAL_FISHEYE",
                                                                "RADIAL_FISHEYE",
                                                                "THIN_PRISM_FISHEYE"};
constexpr std::string_view kSupportedModels =
    "scanplan supports SIMPLE_PINHOLE (0), PINHOLE (1), SIMPLE_RADIAL (2), RADIAL (3) and "
    "OPENCV (4)";

std::string UnsupportedModelNameMessage(std::string_view name) {
  if (std::find(kColmapModelNames.begin(), kColmapModelNames.end(), name) !=
      kColmapModelNames.end()) {
    return fmt::format("camera model {} is a COLMAP model that scanplan does not support; {}", name,
                       kSupportedModels);
  }
  return fmt::format("unknown camera model '{}'; {}", name, kSupportedModels);
}

std::string UnsupportedModelIdMessage(int32_t id) {
  if (id >= 0 && id < static_cast<int32_t>(kColmapModelNames.size())) {
    return fmt::format(
        "camera model id {} ({}) is a COLMAP model that scanplan does not "
        "support; {}",
        id, kColmapModelNames[id], kSupportedModels);
  }
  return fmt::format("unknown camera model id {}; {}", id, kSupportedModels);
}

std::string FileName(std::string_view base, ColmapFormat format) {
  return fmt::format("{}.{}", base, format == ColmapFormat::kText ? "txt" : "bin");
}

// ---------------------------------------------------------------- files

// The whole contents of a file. The buffer is not zero-filled first (that
// alone costs a tenth of reading a large points3D.bin).
struct FileBytes {
  std::unique_ptr<char[]> bytes;
  size_t size = 0;

  std::string_view View() const { return std::string_view(bytes.get(), size); }
};

StatusOr<FileBytes> ReadFile(const fs::path& path) {
  std::ifstream file(path, std::ios::binary);
  if (!file) {
    return FailedPreconditionError(
        fmt::format("{}: cannot open for reading: {}", path.string(), std::strerror(errno)));
  }
  std::error_code error;
  const uintmax_t size = fs::file_size(path, error);
  if (error) {
    return FailedPreconditionError(
        fmt::format("{}: cannot get the file size: {}", path.string(), error.message()));
  }
  FileBytes data{.bytes = std::make_unique_for_overwrite<char[]>(static_cast<size_t>(size)),
                 .size = static_cast<size_t>(size)};
  if (size > 0 && !file.read(data.bytes.get(), static_cast<std::streamsize>(size))) {
    return FailedPreconditionError(
        fmt::format("{}: could read only {} of {} bytes", path.string(), file.gcount(), size));
  }
  return data;
}

// A temporary file name beside `target`, unique within this process and
// across processes.
fs::path TemporaryPathFor(const fs::path& target) {
  static std::atomic<uint64_t> counter{0};
  return target.parent_path() / fmt::format(".{}.tmp.{}.{}", target.filename().string(),
                                            static_cast<long>(::getpid()), counter++);
}

// Bytes on their way to a file, written out in chunks of about 1 MiB, so
// that writing a large model does not hold a second copy of it in memory.
class ChunkedFileWriter {
 public:
  explicit ChunkedFileWriter(std::ofstream* file) : file_(file) {
    buffer_.reserve(kChunkBytes + kChunkBytes / 4);
  }
  // Append here; call FlushIfFull() between records.
  std::string& Buffer() { return buffer_; }
  void FlushIfFull() {
    if (buffer_.size() >= kChunkBytes) Flush();
  }
  void Flush() {
    file_->write(buffer_.data(), static_cast<std::streamsize>(buffer_.size()));
    buffer_.clear();
  }

 private:
  static constexpr size_t kChunkBytes = size_t{1} << 20;
  std::ofstream* file_;
  std::string buffer_;
};

using FileFormatter = std::function<void(ChunkedFileWriter*)>;

Status WriteFileWith(const fs::path& path, const FileFormatter& format) {
  std::ofstream file(path, std::ios::binary | std::ios::trunc);
  if (!file) {
    return FailedPreconditionError(
        fmt::format("{}: cannot open for writing: {}", path.string(), std::strerror(errno)));
  }
  ChunkedFileWriter writer(&file);
  format(&writer);
  writer.Flush();
  file.close();
  if (!file) {
    return FailedPreconditionError(
        fmt::format("{}: writing failed (disk full or not writable?)", path.string()));
  }
  return OkStatus();
}

// Writes all files to temporary names first, then renames them over the
// targets, so that a failure leaves no target partly written.
Status WriteFilesAtomically(const std::vector<std::pair<fs::path, FileFormatter>>& files) {
  std::vector<fs::path> temporaries;
  auto remove_temporaries = [&temporaries] {
    for (const fs::path& temporary : temporaries) {
      std::error_code ignored;
      fs::remove(temporary, ignored);
    }
  };
  for (const auto& [target, format] : files) {
    temporaries.push_back(TemporaryPathFor(target));
    Status status = WriteFileWith(temporaries.back(), format);
    if (!status.ok()) {
      remove_temporaries();
      return status;
    }
  }
  for (size_t i = 0; i < files.size(); ++i) {
    std::error_code error;
    fs::rename(temporaries[i], files[i].first, error);
    if (error) {
      remove_temporaries();
      return FailedPreconditionError(fmt::format("{}: cannot rename {} over it: {}",
                                                 files[i].first.string(), temporaries[i].string(),
                                                 error.message()));
    }
  }
  return OkStatus();
}

// OK when `dir` is an existing folder.
Status CheckModelFolder(const fs::path& dir) {
  std::error_code error;
  const fs::file_status status = fs::status(dir, error);
  if (!fs::exists(status)) {
    return NotFoundError(fmt::format("COLMAP model folder {} does not exist", dir.string()));
  }
  if (!fs::is_directory(status)) {
    return InvalidArgumentError(fmt::format(
        "{} is a file, not a folder; give the folder that holds cameras, images and points3D "
        "(.txt or .bin)",
        dir.string()));
  }
  return OkStatus();
}

bool IsRegularFile(const fs::path& path) {
  std::error_code error;
  return fs::is_regular_file(path, error);
}

// The names of the model files of `format` that `dir` lacks.
std::vector<std::string> MissingFiles(const fs::path& dir, ColmapFormat format) {
  std::vector<std::string> missing;
  for (const std::string_view base : {kCamerasName, kImagesName, kPoints3dName}) {
    const std::string name = FileName(base, format);
    if (!IsRegularFile(dir / name)) missing.push_back(name);
  }
  return missing;
}

// ---------------------------------------------------------------- numbers

enum class ParseResult { kOk, kNotANumber, kNotFinite, kOutOfRange };

// The whole token as a finite double (a leading '+' is accepted).
ParseResult ParseDouble(std::string_view token, double* value) {
  if (!token.empty() && token.front() == '+') token.remove_prefix(1);
  if (token.empty()) return ParseResult::kNotANumber;
  const auto [end, error] = std::from_chars(token.data(), token.data() + token.size(), *value);
  if (end != token.data() + token.size()) return ParseResult::kNotANumber;
  if (error == std::errc::result_out_of_range) return ParseResult::kNotFinite;
  if (error != std::errc()) return ParseResult::kNotANumber;
  if (!std::isfinite(*value)) return ParseResult::kNotFinite;
  return ParseResult::kOk;
}

// The whole token as an integer of type T.
template <typename T>
ParseResult ParseInteger(std::string_view token, T* value) {
  if (token.empty()) return ParseResult::kNotANumber;
  const auto [end, error] = std::from_chars(token.data(), token.data() + token.size(), *value);
  if (error == std::errc::result_out_of_range && end == token.data() + token.size()) {
    return ParseResult::kOutOfRange;
  }
  if (error != std::errc() || end != token.data() + token.size()) return ParseResult::kNotANumber;
  return ParseResult::kOk;
}

// Appends a double as printf("%.17g") would, which is what COLMAP's streams
// with precision(17) write.
void AppendDouble(std::string* out, double value) {
  char buffer[32];
  const auto [end, error] =
      std::to_chars(buffer, buffer + sizeof(buffer), value, std::chars_format::general, 17);
  SCANPLAN_CHECK(error == std::errc()) << "to_chars failed for " << value;
  out->append(buffer, end);
}

template <typename T>
void AppendInteger(std::string* out, T value) {
  char buffer[24];
  const auto [end, error] = std::to_chars(buffer, buffer + sizeof(buffer), value);
  SCANPLAN_CHECK(error == std::errc()) << "to_chars failed";
  out->append(buffer, end);
}

// ---------------------------------------------------------------- text reading

bool IsBlank(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v'; }

std::string_view Trim(std::string_view text) {
  while (!text.empty() && IsBlank(text.front())) text.remove_prefix(1);
  while (!text.empty() && IsBlank(text.back())) text.remove_suffix(1);
  return text;
}

// Splits on runs of blanks into `fields` (reused to avoid allocations).
void SplitFields(std::string_view text, std::vector<std::string_view>* fields) {
  fields->clear();
  size_t i = 0;
  while (i < text.size()) {
    while (i < text.size() && IsBlank(text[i])) ++i;
    const size_t start = i;
    while (i < text.size() && !IsBlank(text[i])) ++i;
    if (i > start) fields->push_back(text.substr(start, i - start));
  }
}

// Lines of a text file, numbered from 1, trimmed.
class LineReader {
 public:
  explicit LineReader(std::string_view data) : data_(data) {}

  // The next line, or false at the end of the file.
  bool Next(std::string_view* line) {
    if (position_ >= data_.size()) return false;
    const size_t end = data_.find('\n', position_);
    const size_t stop = end == std::string_view::npos ? data_.size() : end;
    *line = Trim(data_.substr(position_, stop - position_));
    position_ = stop + 1;
    ++line_number_;
    return true;
  }
  // The next line that is neither empty nor a '#' comment.
  bool NextContent(std::string_view* line) {
    while (Next(line)) {
      if (!line->empty() && line->front() != '#') return true;
    }
    return false;
  }
  size_t line_number() const { return line_number_; }

 private:
  std::string_view data_;
  size_t position_ = 0;
  size_t line_number_ = 0;
};

// Parses the fields of one line; errors are "path:line: ...".
class LineParser {
 public:
  LineParser(const std::string& path, size_t line) : path_(path), line_(line) {}

  Status Error(std::string_view what) const {
    return DataLossError(fmt::format("{}:{}: {}", path_, line_, what));
  }
  // The same file, another line.
  LineParser AtLine(size_t line) const { return LineParser(path_, line); }

  Status Double(std::string_view token, std::string_view name, double* value) const {
    switch (ParseDouble(token, value)) {
      case ParseResult::kOk:
        return OkStatus();
      case ParseResult::kNotFinite:
        return Error(fmt::format("{} = '{}' is not finite", name, token));
      default:
        return Error(fmt::format("{} = '{}' is not a number", name, token));
    }
  }

  template <typename T>
  Status Integer(std::string_view token, std::string_view name, T* value) const {
    if (ParseInteger(token, value) == ParseResult::kOk) return OkStatus();
    return Error(fmt::format("{} = '{}' is not an integer in [{}, {}]", name, token,
                             std::numeric_limits<T>::min(), std::numeric_limits<T>::max()));
  }

 private:
  const std::string& path_;
  size_t line_;
};

// Reads one record per content line (comments and empty lines skipped) with
// `parse_line(parser, fields, lines, &id, &record)` and adds it to
// `records`; a repeated id is an error on that line.
template <typename Id, typename Record, typename ParseLine>
Status ParseTextRecords(const std::string& path, std::string_view data, std::string_view kind,
                        ParseLine parse_line, ColmapRecords<Id, Record>* records) {
  LineReader lines(data);
  std::string_view line;
  std::vector<std::string_view> fields;
  while (lines.NextContent(&line)) {
    const LineParser parser(path, lines.line_number());
    SplitFields(line, &fields);
    Id id{};
    Record record;
    RETURN_IF_ERROR(parse_line(parser, fields, &lines, &id, &record));
    if (!records->Add(id, std::move(record))) {
      return parser.Error(fmt::format("duplicate {} id {}", kind, id));
    }
  }
  return OkStatus();
}

// CAMERA_ID MODEL WIDTH HEIGHT PARAMS[]
Status ParseCameraLine(const LineParser& parser, const std::vector<std::string_view>& fields,
                       LineReader* /*lines*/, uint32_t* camera_id, Camera* camera) {
  if (fields.size() < 4) {
    return parser.Error(
        fmt::format("expected at least 4 fields (CAMERA_ID MODEL WIDTH HEIGHT PARAMS[]), found {}",
                    fields.size()));
  }
  RETURN_IF_ERROR(parser.Integer(fields[0], "CAMERA_ID", camera_id));
  const CameraModelId model_id = CameraModelFromName(fields[1]);
  if (model_id == CameraModelId::kInvalid) {
    return parser.Error(
        fmt::format("camera {}: {}", *camera_id, UnsupportedModelNameMessage(fields[1])));
  }
  const size_t num_params = static_cast<size_t>(CameraModelNumParams(model_id));
  if (fields.size() != 4 + num_params) {
    return parser.Error(fmt::format(
        "camera {}: model {} takes {} parameters ({}): expected {} fields, found {}", *camera_id,
        fields[1], num_params, CameraModelParamsInfo(model_id), 4 + num_params, fields.size()));
  }
  int width = 0;
  int height = 0;
  RETURN_IF_ERROR(parser.Integer(fields[2], "WIDTH", &width));
  RETURN_IF_ERROR(parser.Integer(fields[3], "HEIGHT", &height));
  std::vector<double> params(num_params);
  for (size_t i = 0; i < num_params; ++i) {
    RETURN_IF_ERROR(parser.Double(fields[4 + i], fmt::format("PARAMS[{}]", i), &params[i]));
  }
  StatusOr<Camera> created = Camera::Create(model_id, width, height, std::move(params));
  if (!created.ok()) return parser.Error(created.status().message());
  *camera = std::move(created).value();
  return OkStatus();
}

// X Y POINT3D_ID triples; POINT3D_ID -1 = none.
Status ParsePoints2dLine(const LineParser& parser, std::string_view line, uint32_t image_id,
                         std::vector<ColmapPoint2D>* points2d) {
  std::vector<std::string_view> fields;
  SplitFields(line, &fields);
  if (fields.size() % 3 != 0) {
    return parser.Error(fmt::format(
        "POINTS2D line of image {} has {} fields; expected X Y POINT3D_ID triples (a multiple "
        "of 3). Is the image's second line missing?",
        image_id, fields.size()));
  }
  points2d->resize(fields.size() / 3);
  for (size_t i = 0; i < points2d->size(); ++i) {
    const std::string_view x = fields[3 * i];
    const std::string_view y = fields[3 * i + 1];
    const std::string_view id = fields[3 * i + 2];
    ColmapPoint2D& point = (*points2d)[i];
    if (ParseDouble(x, &point.xy.x()) != ParseResult::kOk ||
        ParseDouble(y, &point.xy.y()) != ParseResult::kOk) {
      const std::string prefix = fmt::format("POINTS2D line of image {}: point2D {}", image_id, i);
      RETURN_IF_ERROR(parser.Double(x, prefix + " X", &point.xy.x()));
      RETURN_IF_ERROR(parser.Double(y, prefix + " Y", &point.xy.y()));
    }
    if (id == "-1") {
      point.point3d_id = kInvalidPoint3dId;
    } else if (ParseInteger(id, &point.point3d_id) != ParseResult::kOk) {
      return parser.Error(fmt::format(
          "POINTS2D line of image {}: point2D {} POINT3D_ID = '{}' is neither -1 nor an "
          "unsigned 64-bit integer",
          image_id, i, id));
    }
  }
  return OkStatus();
}

// IMAGE_ID QW QX QY QZ TX TY TZ CAMERA_ID NAME, then the POINTS2D line.
Status ParseImageLines(const LineParser& parser, const std::vector<std::string_view>& fields,
                       LineReader* lines, uint32_t* image_id, ColmapImage* image) {
  if (fields.size() != 10) {
    return parser.Error(
        fmt::format("expected 10 fields (IMAGE_ID QW QX QY QZ TX TY TZ CAMERA_ID NAME), found {}{}",
                    fields.size(),
                    fields.size() > 10 ? " (images.txt cannot hold image names with spaces)" : ""));
  }
  RETURN_IF_ERROR(parser.Integer(fields[0], "IMAGE_ID", &image->image_id));
  *image_id = image->image_id;
  Eigen::Quaterniond& q = image->cam_from_world.rotation;
  RETURN_IF_ERROR(parser.Double(fields[1], "QW", &q.w()));
  RETURN_IF_ERROR(parser.Double(fields[2], "QX", &q.x()));
  RETURN_IF_ERROR(parser.Double(fields[3], "QY", &q.y()));
  RETURN_IF_ERROR(parser.Double(fields[4], "QZ", &q.z()));
  Eigen::Vector3d& t = image->cam_from_world.translation;
  RETURN_IF_ERROR(parser.Double(fields[5], "TX", &t.x()));
  RETURN_IF_ERROR(parser.Double(fields[6], "TY", &t.y()));
  RETURN_IF_ERROR(parser.Double(fields[7], "TZ", &t.z()));
  RETURN_IF_ERROR(parser.Integer(fields[8], "CAMERA_ID", &image->camera_id));
  image->name = std::string(fields[9]);

  // The POINTS2D line follows directly and may be empty.
  std::string_view line;
  if (!lines->Next(&line)) {
    return parser.Error(fmt::format(
        "image {} has no POINTS2D line (the file ends); each image takes two lines: the pose, "
        "then X Y POINT3D_ID triples (an empty line for none)",
        *image_id));
  }
  const LineParser points_parser = parser.AtLine(lines->line_number());
  if (!line.empty() && line.front() == '#') {
    return points_parser.Error(
        fmt::format("expected the POINTS2D line of image {}, found a comment", *image_id));
  }
  return ParsePoints2dLine(points_parser, line, *image_id, &image->points2d);
}

// POINT3D_ID X Y Z R G B ERROR TRACK[] as IMAGE_ID POINT2D_IDX pairs.
Status ParsePoint3dLine(const LineParser& parser, const std::vector<std::string_view>& fields,
                        LineReader* /*lines*/, uint64_t* point3d_id, ColmapPoint3d* point) {
  if (fields.size() < 8 || (fields.size() - 8) % 2 != 0) {
    return parser.Error(fmt::format(
        "expected 8 fields (POINT3D_ID X Y Z R G B ERROR) followed by IMAGE_ID POINT2D_IDX "
        "pairs, found {}",
        fields.size()));
  }
  RETURN_IF_ERROR(parser.Integer(fields[0], "POINT3D_ID", &point->point3d_id));
  *point3d_id = point->point3d_id;
  RETURN_IF_ERROR(parser.Double(fields[1], "X", &point->xyz.x()));
  RETURN_IF_ERROR(parser.Double(fields[2], "Y", &point->xyz.y()));
  RETURN_IF_ERROR(parser.Double(fields[3], "Z", &point->xyz.z()));
  RETURN_IF_ERROR(parser.Integer(fields[4], "R", &point->rgb[0]));
  RETURN_IF_ERROR(parser.Integer(fields[5], "G", &point->rgb[1]));
  RETURN_IF_ERROR(parser.Integer(fields[6], "B", &point->rgb[2]));
  RETURN_IF_ERROR(parser.Double(fields[7], "ERROR", &point->error));
  point->track.resize((fields.size() - 8) / 2);
  for (size_t i = 0; i < point->track.size(); ++i) {
    ColmapTrackElement& element = point->track[i];
    const std::string_view image_id = fields[8 + 2 * i];
    const std::string_view point2d_idx = fields[9 + 2 * i];
    if (ParseInteger(image_id, &element.image_id) != ParseResult::kOk ||
        ParseInteger(point2d_idx, &element.point2d_idx) != ParseResult::kOk) {
      const std::string prefix = fmt::format("track element {}", i);
      RETURN_IF_ERROR(parser.Integer(image_id, prefix + " IMAGE_ID", &element.image_id));
      RETURN_IF_ERROR(parser.Integer(point2d_idx, prefix + " POINT2D_IDX", &element.point2d_idx));
    }
  }
  return OkStatus();
}

// ---------------------------------------------------------------- text writing

void FormatCamerasText(const ColmapModel& model, ChunkedFileWriter* writer) {
  std::string& out = writer->Buffer();
  out += "# Camera list with one line of data per camera:\n";
  out += "#   CAMERA_ID, MODEL, WIDTH, HEIGHT, PARAMS[]\n";
  out += fmt::format("# Number of cameras: {}\n", model.cameras.size());
  for (const auto& [camera_id, camera] : model.cameras) {
    AppendInteger(&out, camera_id);
    out += ' ';
    out += CameraModelName(camera.model);
    out += ' ';
    AppendInteger(&out, camera.width);
    out += ' ';
    AppendInteger(&out, camera.height);
    for (const double param : camera.params) {
      out += ' ';
      AppendDouble(&out, param);
    }
    out += '\n';
    writer->FlushIfFull();
  }
}

void FormatImagesText(const ColmapModel& model, ChunkedFileWriter* writer) {
  std::string& out = writer->Buffer();
  out += "# Image list with two lines of data per image:\n";
  out += "#   IMAGE_ID, QW, QX, QY, QZ, TX, TY, TZ, CAMERA_ID, NAME\n";
  out += "#   POINTS2D[] as (X, Y, POINT3D_ID)\n";
  out += fmt::format("# Number of images: {}, mean observations per image: ", model.images.size());
  AppendDouble(&out, model.MeanObservationsPerImage());
  out += '\n';
  for (const auto& [image_id, image] : model.images) {
    const Eigen::Quaterniond& q = image.cam_from_world.rotation;
    const Eigen::Vector3d& t = image.cam_from_world.translation;
    AppendInteger(&out, image_id);
    for (const double value : {q.w(), q.x(), q.y(), q.z(), t.x(), t.y(), t.z()}) {
      out += ' ';
      AppendDouble(&out, value);
    }
    out += ' ';
    AppendInteger(&out, image.camera_id);
    out += ' ';
    out += image.name;
    out += '\n';
    for (size_t i = 0; i < image.points2d.size(); ++i) {
      const ColmapPoint2D& point = image.points2d[i];
      if (i > 0) out += ' ';
      AppendDouble(&out, point.xy.x());
      out += ' ';
      AppendDouble(&out, point.xy.y());
      out += ' ';
      if (point.HasPoint3d()) {
        AppendInteger(&out, point.point3d_id);
      } else {
        out += "-1";
      }
    }
    out += '\n';
    writer->FlushIfFull();
  }
}

void FormatPoints3dText(const ColmapModel& model, ChunkedFileWriter* writer) {
  std::string& out = writer->Buffer();
  out += "# 3D point list with one line of data per point:\n";
  out += "#   POINT3D_ID, X, Y, Z, R, G, B, ERROR, TRACK[] as (IMAGE_ID, POINT2D_IDX)\n";
  out += fmt::format("# Number of points: {}, mean track length: ", model.points3d.size());
  AppendDouble(&out, model.MeanTrackLength());
  out += '\n';
  for (const auto& [point3d_id, point] : model.points3d) {
    AppendInteger(&out, point3d_id);
    for (const double value : {point.xyz.x(), point.xyz.y(), point.xyz.z()}) {
      out += ' ';
      AppendDouble(&out, value);
    }
    for (const uint8_t channel : point.rgb) {
      out += ' ';
      AppendInteger(&out, static_cast<int>(channel));
    }
    out += ' ';
    AppendDouble(&out, point.error);
    for (const ColmapTrackElement& element : point.track) {
      out += ' ';
      AppendInteger(&out, element.image_id);
      out += ' ';
      AppendInteger(&out, element.point2d_idx);
    }
    out += '\n';
    writer->FlushIfFull();
  }
}

// ---------------------------------------------------------------- binary

// Little-endian loads and stores of integers and doubles, independent of
// the host's byte order.
template <typename T>
T LoadLittleEndian(const char* bytes) {
  static_assert(std::is_arithmetic_v<T>);
  std::array<char, sizeof(T)> buffer;
  std::memcpy(buffer.data(), bytes, sizeof(T));
  if constexpr (std::endian::native == std::endian::big) {
    std::reverse(buffer.begin(), buffer.end());
  }
  T value;
  std::memcpy(&value, buffer.data(), sizeof(T));
  return value;
}

template <typename T>
void AppendLittleEndian(std::string* out, T value) {
  static_assert(std::is_arithmetic_v<T>);
  std::array<char, sizeof(T)> buffer;
  std::memcpy(buffer.data(), &value, sizeof(T));
  if constexpr (std::endian::native == std::endian::big) {
    std::reverse(buffer.begin(), buffer.end());
  }
  out->append(buffer.data(), sizeof(T));
}

// Reads a binary model file with bounds checks. Errors name the file, the
// record being read (kind, id when known, index, first byte) and the byte
// offset.
class ByteReader {
 public:
  ByteReader(const std::string& path, std::string_view data) : path_(path), data_(data) {}

  size_t Remaining() const { return data_.size() - offset_; }

  // Sets what the messages say is being read.
  void BeginRecord(std::string_view kind, size_t index, size_t count) {
    kind_ = kind;
    index_ = index;
    count_ = count;
    record_start_ = offset_;
    record_id_.reset();
  }
  void SetRecordId(uint64_t id) { record_id_ = id; }

  Status Error(std::string_view what) const {
    return DataLossError(fmt::format("{}: {}{}", path_, RecordContext(), what));
  }

  template <typename T>
  Status Read(std::string_view field, T* value) {
    if (Remaining() < sizeof(T)) {
      return Error(
          fmt::format("truncated: needs {} bytes for {} at byte {}, but the file has {} "
                      "bytes",
                      sizeof(T), field, offset_, data_.size()));
    }
    *value = LoadLittleEndian<T>(data_.data() + offset_);
    offset_ += sizeof(T);
    return OkStatus();
  }
  // For runs whose size was checked with CheckCount.
  template <typename T>
  T ReadUnchecked() {
    const T value = LoadLittleEndian<T>(data_.data() + offset_);
    offset_ += sizeof(T);
    return value;
  }

  // A NUL-terminated string.
  Status ReadString(std::string_view field, std::string* value) {
    const size_t end = data_.find('\0', offset_);
    if (end == std::string_view::npos) {
      return Error(
          fmt::format("truncated: {} starting at byte {} has no terminating NUL before "
                      "the end of the file ({} bytes)",
                      field, offset_, data_.size()));
    }
    value->assign(data_.substr(offset_, end - offset_));
    offset_ = end + 1;
    return OkStatus();
  }

  // OK when `count` items of at least `bytes_each` bytes fit in the rest of
  // the file. Checked before allocating, so a corrupt count cannot make us
  // reserve terabytes.
  Status CheckCount(std::string_view what, uint64_t count, size_t bytes_each) const {
    if (count > Remaining() / bytes_each) {
      return Error(fmt::format(
          "{} = {} needs at least {} bytes each, but only {} bytes remain after byte {}; the "
          "file is truncated or corrupt",
          what, count, bytes_each, Remaining(), offset_));
    }
    return OkStatus();
  }

  // How many of `count` records of at least `bytes_each` bytes can follow:
  // what to reserve, so that a corrupt count cannot make us allocate
  // terabytes (the reads then stop at the end of the file with a message).
  size_t MaxRecords(uint64_t count, size_t bytes_each) const {
    return static_cast<size_t>(std::min<uint64_t>(count, Remaining() / bytes_each));
  }

  Status CheckAtEnd() const {
    if (Remaining() == 0) return OkStatus();
    return DataLossError(fmt::format(
        "{}: {} bytes after the last record (which ends at byte {}); the file is corrupt or not "
        "a COLMAP file",
        path_, Remaining(), offset_));
  }

 private:
  std::string RecordContext() const {
    if (kind_.empty()) return "";
    const std::string id = record_id_ ? fmt::format(" {}", *record_id_) : "";
    return fmt::format("{}{} (record {} of {}, starting at byte {}): ", kind_, id, index_, count_,
                       record_start_);
  }

  const std::string& path_;
  std::string_view data_;
  size_t offset_ = 0;
  std::string_view kind_;
  size_t index_ = 0;
  size_t count_ = 0;
  size_t record_start_ = 0;
  std::optional<uint64_t> record_id_;
};

// Smallest sizes of the records, to bound counts by the file size.
constexpr size_t kMinCameraRecordBytes = 4 + 4 + 8 + 8;
constexpr size_t kMinImageRecordBytes = 4 + 4 * 8 + 3 * 8 + 4 + 1 + 8;
constexpr size_t kPoint2dBytes = 2 * 8 + 8;
constexpr size_t kMinPoint3dRecordBytes = 8 + 3 * 8 + 3 + 8 + 8;
constexpr size_t kTrackElementBytes = 4 + 4;

// Reads the uint64 record count, then that many records with
// `parse_record(&reader, &id, &record)`, adding them to `records`; a
// repeated id or bytes after the last record are errors.
template <typename Id, typename Record, typename ParseRecord>
Status ParseBinaryRecords(const std::string& path, std::string_view data, std::string_view kind,
                          size_t min_record_bytes, ParseRecord parse_record,
                          ColmapRecords<Id, Record>* records) {
  ByteReader reader(path, data);
  uint64_t count = 0;
  RETURN_IF_ERROR(reader.Read(fmt::format("the number of {} records", kind), &count));
  records->Reserve(reader.MaxRecords(count, min_record_bytes));
  for (uint64_t index = 0; index < count; ++index) {
    reader.BeginRecord(kind, index, count);
    Id id{};
    Record record;
    RETURN_IF_ERROR(parse_record(&reader, &id, &record));
    if (!records->Add(id, std::move(record))) {
      return reader.Error(fmt::format("duplicate {} id {}", kind, id));
    }
  }
  return reader.CheckAtEnd();
}

Status ParseCameraRecord(ByteReader* reader, uint32_t* camera_id, Camera* camera) {
  int32_t model_id = 0;
  uint64_t width = 0;
  uint64_t height = 0;
  RETURN_IF_ERROR(reader->Read("camera_id", camera_id));
  reader->SetRecordId(*camera_id);
  RETURN_IF_ERROR(reader->Read("model_id", &model_id));
  RETURN_IF_ERROR(reader->Read("width", &width));
  RETURN_IF_ERROR(reader->Read("height", &height));
  const CameraModelId camera_model = CameraModelFromId(model_id);
  if (camera_model == CameraModelId::kInvalid) {
    return reader->Error(UnsupportedModelIdMessage(model_id));
  }
  constexpr uint64_t kMaxSize = std::numeric_limits<int>::max();
  if (width > kMaxSize || height > kMaxSize) {
    return reader->Error(
        fmt::format("image size {}x{} is beyond {} pixels", width, height, kMaxSize));
  }
  const int num_params = CameraModelNumParams(camera_model);
  std::vector<double> params(num_params);
  for (int i = 0; i < num_params; ++i) {
    RETURN_IF_ERROR(reader->Read(fmt::format("params[{}]", i), &params[i]));
  }
  StatusOr<Camera> created = Camera::Create(camera_model, static_cast<int>(width),
                                            static_cast<int>(height), std::move(params));
  if (!created.ok()) return reader->Error(created.status().message());
  *camera = std::move(created).value();
  return OkStatus();
}

Status ParseImageRecord(ByteReader* reader, uint32_t* image_id, ColmapImage* image) {
  RETURN_IF_ERROR(reader->Read("image_id", &image->image_id));
  *image_id = image->image_id;
  reader->SetRecordId(*image_id);
  Eigen::Quaterniond& q = image->cam_from_world.rotation;
  RETURN_IF_ERROR(reader->Read("qw", &q.w()));
  RETURN_IF_ERROR(reader->Read("qx", &q.x()));
  RETURN_IF_ERROR(reader->Read("qy", &q.y()));
  RETURN_IF_ERROR(reader->Read("qz", &q.z()));
  Eigen::Vector3d& t = image->cam_from_world.translation;
  RETURN_IF_ERROR(reader->Read("tx", &t.x()));
  RETURN_IF_ERROR(reader->Read("ty", &t.y()));
  RETURN_IF_ERROR(reader->Read("tz", &t.z()));
  RETURN_IF_ERROR(reader->Read("camera_id", &image->camera_id));
  RETURN_IF_ERROR(reader->ReadString("the name", &image->name));
  uint64_t num_points2d = 0;
  RETURN_IF_ERROR(reader->Read("num_points2D", &num_points2d));
  RETURN_IF_ERROR(reader->CheckCount("num_points2D", num_points2d, kPoint2dBytes));
  image->points2d.reserve(num_points2d);
  for (uint64_t i = 0; i < num_points2d; ++i) {
    const double x = reader->ReadUnchecked<double>();
    const double y = reader->ReadUnchecked<double>();
    image->points2d.push_back({.xy = {x, y}, .point3d_id = reader->ReadUnchecked<uint64_t>()});
  }
  return OkStatus();
}

Status ParsePoint3dRecord(ByteReader* reader, uint64_t* point3d_id, ColmapPoint3d* point) {
  RETURN_IF_ERROR(reader->Read("point3D_id", &point->point3d_id));
  *point3d_id = point->point3d_id;
  reader->SetRecordId(*point3d_id);
  RETURN_IF_ERROR(reader->Read("x", &point->xyz.x()));
  RETURN_IF_ERROR(reader->Read("y", &point->xyz.y()));
  RETURN_IF_ERROR(reader->Read("z", &point->xyz.z()));
  RETURN_IF_ERROR(reader->Read("r", &point->rgb[0]));
  RETURN_IF_ERROR(reader->Read("g", &point->rgb[1]));
  RETURN_IF_ERROR(reader->Read("b", &point->rgb[2]));
  RETURN_IF_ERROR(reader->Read("error", &point->error));
  uint64_t track_length = 0;
  RETURN_IF_ERROR(reader->Read("track_length", &track_length));
  RETURN_IF_ERROR(reader->CheckCount("track_length", track_length, kTrackElementBytes));
  point->track.resize(track_length);
  for (ColmapTrackElement& element : point->track) {
    element.image_id = reader->ReadUnchecked<uint32_t>();
    element.point2d_idx = reader->ReadUnchecked<uint32_t>();
  }
  return OkStatus();
}

void FormatCamerasBinary(const ColmapModel& model, ChunkedFileWriter* writer) {
  std::string& out = writer->Buffer();
  AppendLittleEndian<uint64_t>(&out, model.cameras.size());
  for (const auto& [camera_id, camera] : model.cameras) {
    AppendLittleEndian<uint32_t>(&out, camera_id);
    AppendLittleEndian<int32_t>(&out, static_cast<int32_t>(camera.model));
    AppendLittleEndian<uint64_t>(&out, static_cast<uint64_t>(camera.width));
    AppendLittleEndian<uint64_t>(&out, static_cast<uint64_t>(camera.height));
    for (const double param : camera.params) AppendLittleEndian<double>(&out, param);
    writer->FlushIfFull();
  }
}

void FormatImagesBinary(const ColmapModel& model, ChunkedFileWriter* writer) {
  std::string& out = writer->Buffer();
  AppendLittleEndian<uint64_t>(&out, model.images.size());
  for (const auto& [image_id, image] : model.images) {
    const Eigen::Quaterniond& q = image.cam_from_world.rotation;
    const Eigen::Vector3d& t = image.cam_from_world.translation;
    AppendLittleEndian<uint32_t>(&out, image_id);
    for (const double value : {q.w(), q.x(), q.y(), q.z(), t.x(), t.y(), t.z()}) {
      AppendLittleEndian<double>(&out, value);
    }
    AppendLittleEndian<uint32_t>(&out, image.camera_id);
    out += image.name;
    out += '\0';
    AppendLittleEndian<uint64_t>(&out, image.points2d.size());
    for (const ColmapPoint2D& point : image.points2d) {
      AppendLittleEndian<double>(&out, point.xy.x());
      AppendLittleEndian<double>(&out, point.xy.y());
      AppendLittleEndian<uint64_t>(&out, point.point3d_id);
    }
    writer->FlushIfFull();
  }
}

void FormatPoints3dBinary(const ColmapModel& model, ChunkedFileWriter* writer) {
  std::string& out = writer->Buffer();
  AppendLittleEndian<uint64_t>(&out, model.points3d.size());
  for (const auto& [point3d_id, point] : model.points3d) {
    AppendLittleEndian<uint64_t>(&out, point3d_id);
    for (const double value : {point.xyz.x(), point.xyz.y(), point.xyz.z()}) {
      AppendLittleEndian<double>(&out, value);
    }
    for (const uint8_t channel : point.rgb) AppendLittleEndian<uint8_t>(&out, channel);
    AppendLittleEndian<double>(&out, point.error);
    AppendLittleEndian<uint64_t>(&out, point.track.size());
    for (const ColmapTrackElement& element : point.track) {
      AppendLittleEndian<uint32_t>(&out, element.image_id);
      AppendLittleEndian<uint32_t>(&out, element.point2d_idx);
    }
    writer->FlushIfFull();
  }
}

// ---------------------------------------------------------------- model reading

// Reads one of the three files into `records`: TXT with `parse_line`, BIN
// with `parse_record` (whose records take at least `min_record_bytes`).
template <typename Id, typename Record, typename ParseLine, typename ParseRecord>
Status ParseModelFile(const fs::path& path, ColmapFormat format, std::string_view kind,
                      size_t min_record_bytes, ParseLine parse_line, ParseRecord parse_record,
                      ColmapRecords<Id, Record>* records) {
  const std::string path_string = path.string();
  ASSIGN_OR_RETURN(const FileBytes data, ReadFile(path));
  if (format == ColmapFormat::kText) {
    return ParseTextRecords(path_string, data.View(), kind, parse_line, records);
  }
  return ParseBinaryRecords(path_string, data.View(), kind, min_record_bytes, parse_record,
                            records);
}

StatusOr<ColmapModel> ReadModel(const fs::path& dir, ColmapFormat format) {
  RETURN_IF_ERROR(CheckModelFolder(dir));
  const std::vector<std::string> missing = MissingFiles(dir, format);
  if (!missing.empty()) {
    return NotFoundError(fmt::format("{}: missing {} (a {} COLMAP model needs {}, {} and {})",
                                     dir.string(), fmt::join(missing, ", "),
                                     format == ColmapFormat::kText ? "TXT" : "BIN",
                                     FileName(kCamerasName, format), FileName(kImagesName, format),
                                     FileName(kPoints3dName, format)));
  }
  ColmapModel model;
  RETURN_IF_ERROR(ParseModelFile(dir / FileName(kCamerasName, format), format, "camera",
                                 kMinCameraRecordBytes, ParseCameraLine, ParseCameraRecord,
                                 &model.cameras));
  RETURN_IF_ERROR(ParseModelFile(dir / FileName(kImagesName, format), format, "image",
                                 kMinImageRecordBytes, ParseImageLines, ParseImageRecord,
                                 &model.images));
  RETURN_IF_ERROR(ParseModelFile(dir / FileName(kPoints3dName, format), format, "point3D",
                                 kMinPoint3dRecordBytes, ParsePoint3dLine, ParsePoint3dRecord,
                                 &model.points3d));
  RETURN_IF_ERROR(
      model.Validate().WithContext(fmt::format("COLMAP model {} is inconsistent", dir.string())));
  return model;
}

}  // namespace

// ---------------------------------------------------------------- ColmapModel

Status ColmapModel::AddCamera(uint32_t camera_id, Camera camera) {
  if (!cameras.Add(camera_id, std::move(camera))) {
    return InvalidArgumentError(fmt::format("camera id {} is already in the model", camera_id));
  }
  return OkStatus();
}

Status ColmapModel::AddImage(ColmapImage image) {
  const uint32_t image_id = image.image_id;
  if (!images.Add(image_id, std::move(image))) {
    return InvalidArgumentError(fmt::format("image id {} is already in the model", image_id));
  }
  return OkStatus();
}

Status ColmapModel::AddPoint3d(ColmapPoint3d point) {
  const uint64_t point3d_id = point.point3d_id;
  if (!points3d.Add(point3d_id, std::move(point))) {
    return InvalidArgumentError(fmt::format("point3D id {} is already in the model", point3d_id));
  }
  return OkStatus();
}

Status ColmapModel::AddPoint3dWithTrack(ColmapPoint3d point) {
  const uint64_t point3d_id = point.point3d_id;
  if (points3d.Contains(point3d_id)) {
    return InvalidArgumentError(fmt::format("point3D id {} is already in the model", point3d_id));
  }
  // Check everything before changing anything.
  for (const ColmapTrackElement& element : point.track) {
    const ColmapImage* image = FindImage(element.image_id);
    if (image == nullptr) {
      return InvalidArgumentError(
          fmt::format("point3D {}: track element names image {}, which is not in the model",
                      point3d_id, element.image_id));
    }
    if (element.point2d_idx >= image->points2d.size()) {
      return InvalidArgumentError(
          fmt::format("point3D {}: track element names point2D {} of image {}, which has {}",
                      point3d_id, element.point2d_idx, element.image_id, image->points2d.size()));
    }
    const ColmapPoint2D& point2d = image->points2d[element.point2d_idx];
    if (point2d.HasPoint3d()) {
      return InvalidArgumentError(
          fmt::format("point3D {}: point2D {} of image {} already observes point3D {}", point3d_id,
                      element.point2d_idx, element.image_id, point2d.point3d_id));
    }
  }
  std::vector<ColmapTrackElement> sorted = point.track;
  const auto less = [](const ColmapTrackElement& a, const ColmapTrackElement& b) {
    return std::pair(a.image_id, a.point2d_idx) < std::pair(b.image_id, b.point2d_idx);
  };
  std::sort(sorted.begin(), sorted.end(), less);
  const auto duplicate = std::adjacent_find(sorted.begin(), sorted.end());
  if (duplicate != sorted.end()) {
    return InvalidArgumentError(
        fmt::format("point3D {}: track lists point2D {} of image {} more than once", point3d_id,
                    duplicate->point2d_idx, duplicate->image_id));
  }
  for (const ColmapTrackElement& element : point.track) {
    FindImage(element.image_id)->points2d[element.point2d_idx].point3d_id = point3d_id;
  }
  return AddPoint3d(std::move(point));
}

size_t ColmapModel::NumObservations() const {
  size_t count = 0;
  for (const auto& [image_id, image] : images) {
    for (const ColmapPoint2D& point : image.points2d) count += point.HasPoint3d() ? 1 : 0;
  }
  return count;
}

double ColmapModel::MeanTrackLength() const {
  if (points3d.empty()) return 0.0;
  return static_cast<double>(NumObservations()) / static_cast<double>(points3d.size());
}

double ColmapModel::MeanObservationsPerImage() const {
  if (images.empty()) return 0.0;
  return static_cast<double>(NumObservations()) / static_cast<double>(images.size());
}

double ColmapModel::MeanReprojectionError() const {
  if (points3d.empty()) return 0.0;
  double sum = 0.0;
  for (const auto& [point3d_id, point] : points3d) sum += point.error;
  return sum / static_cast<double>(points3d.size());
}

Status ColmapModel::Validate() const {
  for (const auto& [camera_id, camera] : cameras) {
    RETURN_IF_ERROR(camera.Validate().WithContext(fmt::format("camera {}", camera_id)));
  }

  // Where each image's points2d start in one flat array, so that every 2D
  // point gets a slot in `listed` (which track lists it).
  std::vector<size_t> first_point2d(images.size() + 1, 0);
  for (size_t i = 0; i < images.size(); ++i) {
    const auto& [image_id, image] = images.at(i);
    if (image.image_id != image_id) {
      return InvalidArgumentError(fmt::format("image stored under id {} says its image_id is {}",
                                              image_id, image.image_id));
    }
    if (!cameras.Contains(image.camera_id)) {
      return InvalidArgumentError(
          fmt::format("image {} ({}) refers to camera {}, which is not in the model", image_id,
                      image.name, image.camera_id));
    }
    const Eigen::Quaterniond& q = image.cam_from_world.rotation;
    if (!q.coeffs().allFinite() || !image.cam_from_world.translation.allFinite()) {
      return InvalidArgumentError(
          fmt::format("image {} ({}): pose is not finite", image_id, image.name));
    }
    if (std::abs(q.norm() - 1.0) > 1e-3) {
      return InvalidArgumentError(fmt::format(
          "image {} ({}): rotation quaternion (qw {} qx {} qy {} qz {}) has norm {}, not 1",
          image_id, image.name, q.w(), q.x(), q.y(), q.z(), q.norm()));
    }
    for (size_t p = 0; p < image.points2d.size(); ++p) {
      const ColmapPoint2D& point = image.points2d[p];
      if (!point.xy.allFinite()) {
        return InvalidArgumentError(fmt::format("image {} ({}): point2D {} ({}, {}) is not finite",
                                                image_id, image.name, p, point.xy.x(),
                                                point.xy.y()));
      }
    }
    first_point2d[i + 1] = first_point2d[i] + image.points2d.size();
  }

  std::vector<bool> listed(first_point2d.back(), false);
  for (const auto& [point3d_id, point] : points3d) {
    if (point.point3d_id != point3d_id) {
      return InvalidArgumentError(fmt::format(
          "point3D stored under id {} says its point3d_id is {}", point3d_id, point.point3d_id));
    }
    if (point3d_id == kInvalidPoint3dId) {
      return InvalidArgumentError(fmt::format(
          "point3D id {} is the invalid id (2^64 - 1), which marks 2D points without a 3D point",
          point3d_id));
    }
    if (!point.xyz.allFinite() || !std::isfinite(point.error)) {
      return InvalidArgumentError(
          fmt::format("point3D {}: position ({}, {}, {}) or error {} is not finite", point3d_id,
                      point.xyz.x(), point.xyz.y(), point.xyz.z(), point.error));
    }
    for (size_t e = 0; e < point.track.size(); ++e) {
      const ColmapTrackElement& element = point.track[e];
      const size_t image_index = images.IndexOf(element.image_id);
      if (image_index == ColmapImages::kNotFound) {
        return InvalidArgumentError(fmt::format(
            "point3D {}: track element {} refers to image {}, which is not in the model",
            point3d_id, e, element.image_id));
      }
      const ColmapImage& image = images.at(image_index).second;
      if (element.point2d_idx >= image.points2d.size()) {
        return InvalidArgumentError(fmt::format(
            "point3D {}: track element {} refers to point2D {} of image {}, which has only {} "
            "points2D",
            point3d_id, e, element.point2d_idx, element.image_id, image.points2d.size()));
      }
      const uint64_t back = image.points2d[element.point2d_idx].point3d_id;
      if (back != point3d_id) {
        return InvalidArgumentError(fmt::format(
            "point3D {}: track element {} refers to point2D {} of image {}, which observes {}",
            point3d_id, e, element.point2d_idx, element.image_id,
            back == kInvalidPoint3dId ? std::string("no point3D (-1)")
                                      : fmt::format("point3D {}", back)));
      }
      const size_t slot = first_point2d[image_index] + element.point2d_idx;
      if (listed[slot]) {
        return InvalidArgumentError(
            fmt::format("point3D {}: track lists point2D {} of image {} more than once", point3d_id,
                        element.point2d_idx, element.image_id));
      }
      listed[slot] = true;
    }
  }

  // Every 2D point that names a 3D point must be listed by that point's
  // track (the checks above make any listing come from the right track).
  // Looking the point up only on failure keeps the common case free of
  // hash lookups.
  for (size_t i = 0; i < images.size(); ++i) {
    const auto& [image_id, image] = images.at(i);
    for (size_t p = 0; p < image.points2d.size(); ++p) {
      const uint64_t point3d_id = image.points2d[p].point3d_id;
      if (point3d_id == kInvalidPoint3dId || listed[first_point2d[i] + p]) continue;
      return InvalidArgumentError(fmt::format(
          "image {} ({}): point2D {} refers to point3D {}, {}", image_id, image.name, p, point3d_id,
          points3d.Contains(point3d_id) ? "whose track does not list it"
                                        : "which is not in the model"));
    }
  }
  return OkStatus();
}

// ---------------------------------------------------------------- entry points

bool IsColmapModelDir(const fs::path& dir) {
  std::error_code error;
  if (!fs::is_directory(dir, error)) return false;
  return MissingFiles(dir, ColmapFormat::kBinary).empty() ||
         MissingFiles(dir, ColmapFormat::kText).empty();
}

StatusOr<ColmapModel> ReadColmapModel(const fs::path& dir) {
  RETURN_IF_ERROR(CheckModelFolder(dir));
  const std::vector<std::string> missing_bin = MissingFiles(dir, ColmapFormat::kBinary);
  if (missing_bin.empty()) return ReadModel(dir, ColmapFormat::kBinary);
  const std::vector<std::string> missing_txt = MissingFiles(dir, ColmapFormat::kText);
  if (missing_txt.empty()) return ReadModel(dir, ColmapFormat::kText);
  if (missing_bin.size() == 3 && missing_txt.size() == 3) {
    return NotFoundError(fmt::format(
        "{} holds no COLMAP model: it needs cameras, images and points3D files, all .bin or "
        "all .txt",
        dir.string()));
  }
  // Name what the more complete of the two sets lacks.
  const bool text = missing_txt.size() < missing_bin.size();
  return NotFoundError(fmt::format(
      "{} holds an incomplete COLMAP model: missing {} (a {} model needs cameras, images and "
      "points3D files)",
      dir.string(), fmt::join(text ? missing_txt : missing_bin, ", "), text ? "TXT" : "BIN"));
}

StatusOr<ColmapModel> ReadColmapModelText(const fs::path& dir) {
  return ReadModel(dir, ColmapFormat::kText);
}

StatusOr<ColmapModel> ReadColmapModelBinary(const fs::path& dir) {
  return ReadModel(dir, ColmapFormat::kBinary);
}

Status WriteColmapModel(const ColmapModel& model, const fs::path& dir, ColmapFormat format) {
  RETURN_IF_ERROR(model.Validate().WithContext("cannot write an inconsistent COLMAP model"));
  for (const auto& [image_id, image] : model.images) {
    if (format == ColmapFormat::kText &&
        (image.name.empty() || std::any_of(image.name.begin(), image.name.end(),
                                           [](char c) { return IsBlank(c) || c == '\n'; }))) {
      return InvalidArgumentError(fmt::format(
          "image {}: name '{}' cannot be stored in images.txt (it is empty or holds whitespace); "
          "write BIN instead",
          image_id, image.name));
    }
    if (image.name.find('\0') != std::string::npos) {
      return InvalidArgumentError(fmt::format(
          "image {}: name holds a NUL byte, which COLMAP files cannot store", image_id));
    }
  }

  std::error_code error;
  if (fs::exists(dir, error) && !fs::is_directory(dir, error)) {
    return InvalidArgumentError(fmt::format(
        "{} is a file, not a folder; cannot write a COLMAP model into it", dir.string()));
  }
  fs::create_directories(dir, error);
  if (error) {
    return FailedPreconditionError(
        fmt::format("cannot create the folder {}: {}", dir.string(), error.message()));
  }

  const bool text = format == ColmapFormat::kText;
  auto formatter = [&model](void (*format_file)(const ColmapModel&, ChunkedFileWriter*)) {
    return [&model, format_file](ChunkedFileWriter* writer) { format_file(model, writer); };
  };
  const std::vector<std::pair<fs::path, FileFormatter>> files = {
      {dir / FileName(kCamerasName, format),
       formatter(text ? FormatCamerasText : FormatCamerasBinary)},
      {dir / FileName(kImagesName, format),
       formatter(text ? FormatImagesText : FormatImagesBinary)},
      {dir / FileName(kPoints3dName, format),
       formatter(text ? FormatPoints3dText : FormatPoints3dBinary)},
  };
  return WriteFilesAtomically(files);
}

std::vector<Eigen::Vector3d> ModelPointPositions(const ColmapModel& model, int min_track_length) {
  std::vector<Eigen::Vector3d> positions;
  positions.reserve(model.points3d.size());
  for (const auto& [id, point] : model.points3d) {
    if (static_cast<int>(point.track.size()) >= min_track_length) positions.push_back(point.xyz);
  }
  return positions;
}

}  // namespace scanplan
