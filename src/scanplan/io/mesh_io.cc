#include "scanplan/io/mesh_io.h"

#include <assimp/BaseImporter.h>
#include <assimp/DefaultIOSystem.h>
#include <assimp/config.h>
#include <assimp/material.h>
#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <assimp/DefaultLogger.hpp>
#include <assimp/Importer.hpp>
#include <assimp/LogStream.hpp>
#include <bit>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstring>
#include <fstream>
#include <functional>
#include <iterator>
#include <limits>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <string_view>

#include "scanplan/io/image_io.h"
#include "scanplan/util/log.h"

namespace scanplan {
namespace {

namespace fs = std::filesystem;

// ---------------------------------------------------------------------------
// Shared: what a reader produces before ReadMesh / ReadPointCloud decide.

// A mesh that may have no triangles (a point cloud) plus where its textures
// came from, so errors can name them.
struct LoadedGeometry {
  TriangleMesh mesh;
  size_t dropped_primitives = 0;  // points and lines Assimp delivered as faces
};

// How readers treat textures: a point-cloud read does not need them.
struct TextureLoading {
  bool load = true;
  bool ignore_missing = false;
};

// Loads a texture image for `material_name` of `model`, or returns -1 (after
// a warning) when it is missing and missing textures are tolerated.
// `cache` maps the resolved path to its index in mesh.textures.
StatusOr<int> LoadTextureFile(const fs::path& model, std::string_view material_name,
                              const fs::path& image_path, const TextureLoading& loading,
                              std::map<std::string, int>& cache, TriangleMesh& mesh) {
  const std::string key = image_path.lexically_normal().string();
  if (auto it = cache.find(key); it != cache.end()) return it->second;
  StatusOr<Image> image = ReadImage(image_path);
  if (!image.ok()) {
    const Status status = image.status().WithContext(
        fmt::format("{}: texture of material '{}'", model.string(), material_name));
    if (!loading.ignore_missing) {
      return Status(status.code(), status.message() +
                                       " (set MeshReadOptions::ignore_missing_textures to "
                                       "read the mesh without it)");
    }
    LogWarning("{}; reading the mesh without it", status.message());
    cache[key] = -1;
    return -1;
  }
  mesh.textures.push_back(std::move(image).value());
  const int index = static_cast<int>(mesh.textures.size()) - 1;
  cache[key] = index;
  return index;
}

// ---------------------------------------------------------------------------
// PLY reader. Grammar (Paul Bourke's PLY description, as MeshLab writes it):
//
//   ply
//   format ascii|binary_little_endian|binary_big_endian 1.0
//   comment ... | obj_info ...                  (any number, anywhere)
//   element <name> <count>
//   property <type> <name>                      (scalar)
//   property list <count type> <item type> <name>
//   ...
//   end_header
//   <body: the elements in header order; ascii: one instance per line>

enum class PlyType { kInt8, kUint8, kInt16, kUint16, kInt32, kUint32, kFloat32, kFloat64 };

std::optional<PlyType> ParsePlyType(std::string_view name) {
  static const std::pair<std::string_view, PlyType> kTypes[] = {
      {"char", PlyType::kInt8},      {"int8", PlyType::kInt8},       {"uchar", PlyType::kUint8},
      {"uint8", PlyType::kUint8},    {"short", PlyType::kInt16},     {"int16", PlyType::kInt16},
      {"ushort", PlyType::kUint16},  {"uint16", PlyType::kUint16},   {"int", PlyType::kInt32},
      {"int32", PlyType::kInt32},    {"uint", PlyType::kUint32},     {"uint32", PlyType::kUint32},
      {"float", PlyType::kFloat32},  {"float32", PlyType::kFloat32}, {"double", PlyType::kFloat64},
      {"float64", PlyType::kFloat64}};
  for (const auto& [type_name, type] : kTypes) {
    if (name == type_name) return type;
  }
  return std::nullopt;
}

size_t PlyTypeSize(PlyType type) {
  switch (type) {
    case PlyType::kInt8:
    case PlyType::kUint8:
      return 1;
    case PlyType::kInt16:
    case PlyType::kUint16:
      return 2;
    case PlyType::kInt32:
    case PlyType::kUint32:
    case PlyType::kFloat32:
      return 4;
    case PlyType::kFloat64:
      return 8;
  }
  return 0;
}

bool IsFloatType(PlyType type) { return type == PlyType::kFloat32 || type == PlyType::kFloat64; }

// What a vertex or face property means to scanplan.
enum class Slot { kNone, kX, kY, kZ, kNx, kNy, kNz, kRed, kGreen, kBlue, kU, kV, kIndices };

struct PlyProperty {
  std::string name;
  PlyType type = PlyType::kFloat32;  // item type for a list
  bool is_list = false;
  PlyType count_type = PlyType::kUint8;
  Slot slot = Slot::kNone;
};

struct PlyElement {
  std::string name;
  size_t count = 0;
  int line = 0;  // header line that declared it (1-based)
  std::vector<PlyProperty> properties;
};

enum class PlyFormat { kAscii, kBinaryLittleEndian, kBinaryBigEndian };

struct PlyHeader {
  PlyFormat format = PlyFormat::kAscii;
  std::vector<PlyElement> elements;
  std::string texture_file;  // "comment TextureFile <name>" (MeshLab)
  size_t body_offset = 0;    // first byte after "end_header\n"
  int body_line = 0;         // 1-based line number of the first body line (ascii)
};

std::vector<std::string_view> SplitWords(std::string_view line) {
  std::vector<std::string_view> words;
  size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
    const size_t start = i;
    while (i < line.size() && line[i] != ' ' && line[i] != '\t') ++i;
    if (i > start) words.push_back(line.substr(start, i - start));
  }
  return words;
}

Slot VertexSlot(std::string_view name) {
  static const std::pair<std::string_view, Slot> kSlots[] = {{"x", Slot::kX},
                                                             {"y", Slot::kY},
                                                             {"z", Slot::kZ},
                                                             {"nx", Slot::kNx},
                                                             {"ny", Slot::kNy},
                                                             {"nz", Slot::kNz},
                                                             {"red", Slot::kRed},
                                                             {"green", Slot::kGreen},
                                                             {"blue", Slot::kBlue},
                                                             {"diffuse_red", Slot::kRed},
                                                             {"diffuse_green", Slot::kGreen},
                                                             {"diffuse_blue", Slot::kBlue},
                                                             {"s", Slot::kU},
                                                             {"t", Slot::kV},
                                                             {"u", Slot::kU},
                                                             {"v", Slot::kV},
                                                             {"texture_u", Slot::kU},
                                                             {"texture_v", Slot::kV},
                                                             {"texture_s", Slot::kU},
                                                             {"texture_t", Slot::kV}};
  for (const auto& [slot_name, slot] : kSlots) {
    if (name == slot_name) return slot;
  }
  return Slot::kNone;
}

StatusOr<PlyHeader> ParsePlyHeader(const fs::path& path, const std::vector<uint8_t>& bytes) {
  const std::string name = path.string();
  const std::string_view text(reinterpret_cast<const char*>(bytes.data()), bytes.size());
  PlyHeader header;
  size_t pos = 0;
  int line_number = 0;
  bool have_format = false;
  auto error = [&](std::string_view what) {
    return DataLossError(fmt::format("{}:{}: {}", name, line_number, what));
  };
  while (true) {
    if (pos >= text.size()) {
      return DataLossError(fmt::format(
          "{}: the PLY header has no end_header line (file ends at line {}); is it truncated?",
          name, line_number));
    }
    size_t end = text.find('\n', pos);
    const bool last_line = end == std::string_view::npos;
    if (last_line) end = text.size();
    std::string_view line = text.substr(pos, end - pos);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    pos = std::min(end + 1, text.size());
    ++line_number;
    if (last_line && line_number > 1 && line != "end_header") {
      return DataLossError(fmt::format(
          "{}:{}: the file ends inside the PLY header, before end_header; is it truncated?", name,
          line_number));
    }
    if (line_number == 1) {
      if (line != "ply" && line != "PLY") {
        return DataLossError(
            fmt::format("{}:1: not a PLY file (the first line must be 'ply', found '{}')", name,
                        line.substr(0, 40)));
      }
      continue;
    }
    const std::vector<std::string_view> words = SplitWords(line);
    if (words.empty()) continue;
    const std::string_view keyword = words[0];
    if (keyword == "comment" || keyword == "obj_info") {
      if (words.size() >= 3 && words[1] == "TextureFile") {
        const size_t at = line.find("TextureFile") + std::string_view("TextureFile").size();
        std::string_view file = line.substr(at);
        while (!file.empty() && (file.front() == ' ' || file.front() == '\t'))
          file.remove_prefix(1);
        header.texture_file = std::string(file);
      }
    } else if (keyword == "format") {
      if (words.size() != 3 || words[2] != "1.0") {
        return error("expected 'format <ascii|binary_little_endian|binary_big_endian> 1.0'");
      }
      if (words[1] == "ascii") {
        header.format = PlyFormat::kAscii;
      } else if (words[1] == "binary_little_endian") {
        header.format = PlyFormat::kBinaryLittleEndian;
      } else if (words[1] == "binary_big_endian") {
        header.format = PlyFormat::kBinaryBigEndian;
      } else {
        return error(fmt::format("unknown PLY format '{}'", words[1]));
      }
      have_format = true;
    } else if (keyword == "element") {
      size_t count = 0;
      if (words.size() != 3 ||
          std::from_chars(words[2].data(), words[2].data() + words[2].size(), count).ec !=
              std::errc() ||
          std::from_chars(words[2].data(), words[2].data() + words[2].size(), count).ptr !=
              words[2].data() + words[2].size()) {
        return error("expected 'element <name> <count>' with a non-negative integer count");
      }
      header.elements.push_back(
          PlyElement{.name = std::string(words[1]), .count = count, .line = line_number});
    } else if (keyword == "property") {
      if (header.elements.empty()) return error("'property' before any 'element'");
      PlyElement& element = header.elements.back();
      PlyProperty property;
      if (words.size() >= 2 && words[1] == "list") {
        if (words.size() != 5)
          return error("expected 'property list <count type> <item type> <name>'");
        const std::optional<PlyType> count_type = ParsePlyType(words[2]);
        const std::optional<PlyType> item_type = ParsePlyType(words[3]);
        if (!count_type || !item_type || IsFloatType(*count_type)) {
          return error(
              fmt::format("bad list types '{} {}' (count: an integer type; items: "
                          "char, uchar, short, ushort, int, uint, float, double)",
                          words[2], words[3]));
        }
        property = PlyProperty{.name = std::string(words[4]),
                               .type = *item_type,
                               .is_list = true,
                               .count_type = *count_type};
      } else {
        if (words.size() != 3) return error("expected 'property <type> <name>'");
        const std::optional<PlyType> type = ParsePlyType(words[1]);
        if (!type) {
          return error(
              fmt::format("unknown property type '{}' (char, uchar, short, ushort, int, "
                          "uint, float, double or their int8..float64 names)",
                          words[1]));
        }
        property = PlyProperty{.name = std::string(words[2]), .type = *type};
      }
      if (element.name == "vertex" && !property.is_list) property.slot = VertexSlot(property.name);
      if (element.name == "face" && property.is_list &&
          (property.name == "vertex_indices" || property.name == "vertex_index")) {
        property.slot = Slot::kIndices;
      }
      element.properties.push_back(std::move(property));
    } else if (keyword == "end_header") {
      break;
    } else {
      return error(fmt::format("unknown header keyword '{}'", keyword));
    }
  }
  if (!have_format)
    return DataLossError(fmt::format("{}: the PLY header has no 'format' line", name));
  header.body_offset = pos;
  header.body_line = line_number + 1;
  for (const PlyElement& element : header.elements) {
    if (element.name == "vertex" && element.count > 0) {
      for (Slot needed : {Slot::kX, Slot::kY, Slot::kZ}) {
        if (std::none_of(element.properties.begin(), element.properties.end(),
                         [&](const PlyProperty& p) { return p.slot == needed; })) {
          return DataLossError(fmt::format("{}:{}: element vertex lacks property {}", name,
                                           element.line,
                                           needed == Slot::kX   ? "x"
                                           : needed == Slot::kY ? "y"
                                                                : "z"));
        }
      }
    }
    if (element.name == "face" && element.count > 0 &&
        std::none_of(element.properties.begin(), element.properties.end(),
                     [](const PlyProperty& p) { return p.slot == Slot::kIndices; })) {
      return DataLossError(fmt::format(
          "{}:{}: element face lacks 'property list <count type> <int type> vertex_indices'", name,
          element.line));
    }
  }
  return header;
}

// Collects decoded values into the mesh. The vertex slots of one vertex are
// gathered in `values`, then stored.
class PlyBuilder {
 public:
  PlyBuilder(const PlyHeader& header, TriangleMesh& mesh) : mesh_(mesh) {
    for (const PlyElement& element : header.elements) {
      if (element.name != "vertex") continue;
      for (const PlyProperty& p : element.properties) {
        has_[static_cast<int>(p.slot)] = true;
        if (p.slot == Slot::kRed) color_scale_ = ColorScale(p.type);
      }
      const size_t reserve = std::min<size_t>(element.count, size_t{1} << 26);
      mesh_.positions.reserve(reserve);
      if (Has(Slot::kRed)) mesh_.colors.reserve(reserve);
      if (Has(Slot::kNx)) mesh_.normals.reserve(reserve);
      if (Has(Slot::kU)) mesh_.uvs.reserve(reserve);
    }
  }

  static float ColorScale(PlyType type) {
    switch (type) {
      case PlyType::kFloat32:
      case PlyType::kFloat64:
        return 1.0f;
      case PlyType::kUint16:
      case PlyType::kInt16:
        return 1.0f / 65535.0f;
      default:
        return 1.0f / 255.0f;
    }
  }

  void SetValue(Slot slot, double value) { values_[static_cast<int>(slot)] = value; }

  void EndVertex() {
    auto v = [&](Slot s) { return values_[static_cast<int>(s)]; };
    mesh_.positions.emplace_back(v(Slot::kX), v(Slot::kY), v(Slot::kZ));
    if (Has(Slot::kNx) && Has(Slot::kNy) && Has(Slot::kNz)) {
      mesh_.normals.emplace_back(v(Slot::kNx), v(Slot::kNy), v(Slot::kNz));
    }
    if (Has(Slot::kRed) && Has(Slot::kGreen) && Has(Slot::kBlue)) {
      mesh_.colors.emplace_back(Eigen::Vector3f(v(Slot::kRed), v(Slot::kGreen), v(Slot::kBlue)) *
                                color_scale_);
    }
    if (Has(Slot::kU) && Has(Slot::kV)) mesh_.uvs.emplace_back(v(Slot::kU), v(Slot::kV));
  }

  // A face's corner indices; polygons become triangle fans (0,i,i+1).
  Status AddFace(const std::vector<int64_t>& corners, size_t face_index, const std::string& where) {
    if (corners.size() < 3) {
      return DataLossError(fmt::format("{}: face {} has {} vertex indices; a face needs at least 3",
                                       where, face_index, corners.size()));
    }
    for (int64_t c : corners) {
      if (c < 0 || c > std::numeric_limits<int>::max()) {
        return DataLossError(fmt::format("{}: face {} refers to vertex {}", where, face_index, c));
      }
    }
    for (size_t i = 1; i + 1 < corners.size(); ++i) {
      mesh_.triangles.emplace_back(static_cast<int>(corners[0]), static_cast<int>(corners[i]),
                                   static_cast<int>(corners[i + 1]));
      face_of_triangle_.push_back(face_index);
    }
    return OkStatus();
  }

  // Face indices are checked once all elements are read (a face element may
  // come before the vertex element).
  Status CheckIndices(const std::string& name) const {
    const int64_t n = static_cast<int64_t>(mesh_.positions.size());
    for (size_t t = 0; t < mesh_.triangles.size(); ++t) {
      for (int k = 0; k < 3; ++k) {
        if (mesh_.triangles[t][k] >= n) {
          return DataLossError(fmt::format(
              "{}: face {} refers to vertex {}, but there are {} vertices (indices are 0-based)",
              name, face_of_triangle_[t], mesh_.triangles[t][k], n));
        }
      }
    }
    return OkStatus();
  }

 private:
  bool Has(Slot slot) const { return has_[static_cast<int>(slot)]; }

  TriangleMesh& mesh_;
  bool has_[static_cast<int>(Slot::kIndices) + 1] = {};
  double values_[static_cast<int>(Slot::kIndices) + 1] = {};
  float color_scale_ = 1.0f / 255.0f;
  std::vector<size_t> face_of_triangle_;
};

// A PLY list value as a vertex index: a whole number within int64 (AddFace
// then checks it against the vertex count), else nullopt, where the cast
// would be undefined (an ASCII index of 1e85, fuzz_mesh_other).
std::optional<int64_t> AsVertexIndex(double value) {
  if (!(std::fabs(value) < 9.0e18) || value != std::floor(value)) return std::nullopt;
  return static_cast<int64_t>(value);
}

Status ReadPlyAsciiBody(const fs::path& path, const std::vector<uint8_t>& bytes,
                        const PlyHeader& header, PlyBuilder& builder) {
  const std::string name = path.string();
  const std::string_view text(reinterpret_cast<const char*>(bytes.data()), bytes.size());
  size_t pos = header.body_offset;
  int line_number = header.body_line - 1;
  // Next non-empty line, or nullopt at the end of the file.
  auto next_line = [&]() -> std::optional<std::string_view> {
    while (pos < text.size()) {
      size_t end = text.find('\n', pos);
      if (end == std::string_view::npos) end = text.size();
      std::string_view line = text.substr(pos, end - pos);
      pos = end + 1;
      ++line_number;
      if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
      if (line.find_first_not_of(" \t") != std::string_view::npos) return line;
    }
    return std::nullopt;
  };
  std::vector<std::string_view> words;
  std::vector<int64_t> corners;
  for (const PlyElement& element : header.elements) {
    // Values an instance needs without its lists' items, for the message.
    for (size_t i = 0; i < element.count; ++i) {
      const std::optional<std::string_view> line = next_line();
      if (!line) {
        return DataLossError(fmt::format(
            "{}: the file ends after {} of the {} '{}' elements the header declares (line {}); "
            "is it truncated or the count wrong?",
            name, i, element.count, element.name, element.line));
      }
      words = SplitWords(*line);
      size_t w = 0;
      auto where = [&] { return fmt::format("{}:{}", name, line_number); };
      auto parse = [&](double& value) -> Status {
        if (w >= words.size()) {
          return DataLossError(fmt::format(
              "{}: {} {} has {} values, expected more (the header declares {} properties at "
              "line {})",
              where(), element.name, i, words.size(), element.properties.size(), element.line));
        }
        const std::string_view word = words[w++];
        const auto [end, ec] = std::from_chars(word.data(), word.data() + word.size(), value);
        if (ec != std::errc() || end != word.data() + word.size()) {
          return DataLossError(
              fmt::format("{}: {} {}: '{}' is not a number", where(), element.name, i, word));
        }
        return OkStatus();
      };
      corners.clear();
      for (const PlyProperty& property : element.properties) {
        double value = 0.0;
        RETURN_IF_ERROR(parse(value));
        if (!property.is_list) {
          if (property.slot != Slot::kNone) builder.SetValue(property.slot, value);
          continue;
        }
        if (!(value >= 0.0 && value <= 1e6) || value != std::floor(value)) {
          return DataLossError(fmt::format("{}: {} {}: bad list length '{}'", where(), element.name,
                                           i, words[w - 1]));
        }
        const size_t length = static_cast<size_t>(value);
        for (size_t k = 0; k < length; ++k) {
          RETURN_IF_ERROR(parse(value));
          if (property.slot != Slot::kIndices) continue;
          const std::optional<int64_t> index = AsVertexIndex(value);
          if (!index) {
            return DataLossError(fmt::format("{}: {} {}: '{}' is not a vertex index", where(),
                                             element.name, i, words[w - 1]));
          }
          corners.push_back(*index);
        }
      }
      if (w != words.size()) {
        return DataLossError(fmt::format(
            "{}: {} {} has {} values, expected {} (header line {}); is the element count or "
            "property list wrong?",
            where(), element.name, i, words.size(), w, element.line));
      }
      if (element.name == "vertex") builder.EndVertex();
      if (element.name == "face") RETURN_IF_ERROR(builder.AddFace(corners, i, where()));
    }
  }
  if (next_line()) {
    return DataLossError(fmt::format(
        "{}:{}: data after the last element the header declares; is an element count wrong?", name,
        line_number));
  }
  return OkStatus();
}

template <typename T>
T LoadScalar(const uint8_t* p, bool swap) {
  std::array<uint8_t, sizeof(T)> raw;
  std::memcpy(raw.data(), p, sizeof(T));
  if (swap) std::reverse(raw.begin(), raw.end());
  return std::bit_cast<T>(raw);
}

double LoadPly(const uint8_t* p, PlyType type, bool swap) {
  switch (type) {
    case PlyType::kInt8:
      return static_cast<int8_t>(*p);
    case PlyType::kUint8:
      return *p;
    case PlyType::kInt16:
      return LoadScalar<int16_t>(p, swap);
    case PlyType::kUint16:
      return LoadScalar<uint16_t>(p, swap);
    case PlyType::kInt32:
      return LoadScalar<int32_t>(p, swap);
    case PlyType::kUint32:
      return LoadScalar<uint32_t>(p, swap);
    case PlyType::kFloat32:
      return LoadScalar<float>(p, swap);
    case PlyType::kFloat64:
      return LoadScalar<double>(p, swap);
  }
  return 0.0;
}

Status ReadPlyBinaryBody(const fs::path& path, const std::vector<uint8_t>& bytes,
                         const PlyHeader& header, PlyBuilder& builder) {
  const std::string name = path.string();
  const bool swap =
      (header.format == PlyFormat::kBinaryBigEndian) != (std::endian::native == std::endian::big);
  const uint8_t* const data = bytes.data();
  const size_t size = bytes.size();
  size_t pos = header.body_offset;
  std::vector<int64_t> corners;
  for (const PlyElement& element : header.elements) {
    size_t fixed_size = 0;  // bytes of one instance without list items
    for (const PlyProperty& p : element.properties) {
      fixed_size += PlyTypeSize(p.is_list ? p.count_type : p.type);
    }
    // Cheap early check that also stops absurd counts from a garbage header.
    if (fixed_size > 0 && element.count > (size - pos) / fixed_size) {
      return DataLossError(fmt::format(
          "{}: truncated: the header declares {} '{}' elements of at least {} bytes (line {}), "
          "but only {} bytes follow",
          name, element.count, element.name, fixed_size, element.line, size - pos));
    }
    for (size_t i = 0; i < element.count; ++i) {
      corners.clear();
      for (const PlyProperty& property : element.properties) {
        const PlyType head_type = property.is_list ? property.count_type : property.type;
        const size_t head_size = PlyTypeSize(head_type);
        if (pos + head_size > size) {
          return DataLossError(fmt::format("{}: truncated: the file ends inside {} {} of {}", name,
                                           element.name, i, element.count));
        }
        const double value = LoadPly(data + pos, head_type, swap);
        pos += head_size;
        if (!property.is_list) {
          if (property.slot != Slot::kNone) builder.SetValue(property.slot, value);
          continue;
        }
        if (value < 0) {
          return DataLossError(
              fmt::format("{}: {} {}: negative list length {}", name, element.name, i, value));
        }
        const size_t length = static_cast<size_t>(value);
        const size_t item_size = PlyTypeSize(property.type);
        if (length > (size - pos) / item_size) {
          return DataLossError(fmt::format("{}: truncated: the file ends inside {} {} of {}", name,
                                           element.name, i, element.count));
        }
        if (property.slot == Slot::kIndices) {
          for (size_t k = 0; k < length; ++k) {
            const double value = LoadPly(data + pos + k * item_size, property.type, swap);
            const std::optional<int64_t> index = AsVertexIndex(value);
            if (!index) {
              return DataLossError(
                  fmt::format("{}: {} {}: {} is not a vertex index", name, element.name, i, value));
            }
            corners.push_back(*index);
          }
        }
        pos += length * item_size;
      }
      if (element.name == "vertex") builder.EndVertex();
      if (element.name == "face") {
        RETURN_IF_ERROR(builder.AddFace(corners, i, name));
      }
    }
  }
  if (pos < size) {
    LogDebug("{}: {} bytes after the last PLY element ignored", name, size - pos);
  }
  return OkStatus();
}

StatusOr<LoadedGeometry> ReadPly(const fs::path& path, const TextureLoading& loading) {
  ASSIGN_OR_RETURN(const std::vector<uint8_t> bytes, ReadFileBytes(path, "mesh"));
  ASSIGN_OR_RETURN(const PlyHeader header, ParsePlyHeader(path, bytes));
  LoadedGeometry geometry;
  TriangleMesh& mesh = geometry.mesh;
  PlyBuilder builder(header, mesh);
  if (header.format == PlyFormat::kAscii) {
    RETURN_IF_ERROR(ReadPlyAsciiBody(path, bytes, header, builder));
  } else {
    RETURN_IF_ERROR(ReadPlyBinaryBody(path, bytes, header, builder));
  }
  RETURN_IF_ERROR(builder.CheckIndices(path.string()));
  if (loading.load && !header.texture_file.empty() && !mesh.triangles.empty()) {
    std::map<std::string, int> cache;
    ASSIGN_OR_RETURN(const int texture,
                     LoadTextureFile(path, "TextureFile", path.parent_path() / header.texture_file,
                                     loading, cache, mesh));
    mesh.materials.push_back(Material{.name = "TextureFile", .texture = texture});
  }
  return geometry;
}

// ---------------------------------------------------------------------------
// Assimp.

// Assimp's log lines go to scanplan's log at debug level. Assimp has one
// global logger; it is created once, only if nobody else made one.
class AssimpLogStream : public Assimp::LogStream {
 public:
  void write(const char* message) override {
    std::string_view text(message);
    while (!text.empty() && (text.back() == '\n' || text.back() == '\r')) text.remove_suffix(1);
    LogDebug("assimp: {}", text);
  }
};

void RouteAssimpLogOnce() {
  static std::once_flag once;
  std::call_once(once, [] {
    if (!Assimp::DefaultLogger::isNullLogger()) return;
    Assimp::DefaultLogger::create(nullptr, Assimp::Logger::NORMAL, 0);
    Assimp::DefaultLogger::get()->attachStream(new AssimpLogStream(),
                                               Assimp::Logger::Debugging | Assimp::Logger::Info |
                                                   Assimp::Logger::Warn | Assimp::Logger::Err);
  });
}

// Assimp's file system, noting which .mtl files an OBJ pulled in: map_Kd
// paths are relative to the MTL file, which Assimp does not report.
class RecordingIOSystem : public Assimp::DefaultIOSystem {
 public:
  explicit RecordingIOSystem(std::vector<std::string>* opened) : opened_(opened) {}
  Assimp::IOStream* Open(const char* file, const char* mode) override {
    Assimp::IOStream* stream = Assimp::DefaultIOSystem::Open(file, mode);
    if (stream != nullptr) opened_->push_back(file);
    return stream;
  }

 private:
  std::vector<std::string>* opened_;
};

Eigen::Matrix4d ToEigen(const aiMatrix4x4& m) {
  Eigen::Matrix4d out;
  out << m.a1, m.a2, m.a3, m.a4, m.b1, m.b2, m.b3, m.b4, m.c1, m.c2, m.c3, m.c4, m.d1, m.d2, m.d3,
      m.d4;
  return out;
}

// glTF/OBJ URIs may be percent-encoded ("my%20texture.png").
std::string PercentDecode(std::string_view text) {
  std::string out;
  for (size_t i = 0; i < text.size(); ++i) {
    int value = 0;
    if (text[i] == '%' && i + 2 < text.size() &&
        std::from_chars(text.data() + i + 1, text.data() + i + 3, value, 16).ptr ==
            text.data() + i + 3) {
      out.push_back(static_cast<char>(value));
      i += 2;
    } else {
      out.push_back(text[i]);
    }
  }
  return out;
}

// The texture of material `m`, or -1 when it has none.
StatusOr<int> LoadAssimpTexture(const fs::path& path, const aiScene& scene,
                                const aiMaterial& material, std::string_view material_name,
                                const std::vector<fs::path>& search_dirs,
                                const TextureLoading& loading, std::map<std::string, int>& cache,
                                TriangleMesh& mesh) {
  aiString texture_path;
  if (material.GetTexture(aiTextureType_DIFFUSE, 0, &texture_path) != AI_SUCCESS &&
      material.GetTexture(aiTextureType_BASE_COLOR, 0, &texture_path) != AI_SUCCESS) {
    return -1;
  }
  const std::string reference = texture_path.C_Str();
  if (reference.empty()) return -1;
  if (const aiTexture* embedded = scene.GetEmbeddedTexture(reference.c_str())) {
    const std::string key = "embedded:" + reference;
    if (auto it = cache.find(key); it != cache.end()) return it->second;
    const std::string name = fmt::format("{}: embedded texture '{}' of material '{}'",
                                         path.string(), reference, material_name);
    Image image;
    if (embedded->mHeight == 0) {  // compressed file bytes (PNG, JPEG), mWidth of them
      StatusOr<Image> decoded =
          DecodeImage(reinterpret_cast<const uint8_t*>(embedded->pcData), embedded->mWidth, name);
      if (!decoded.ok()) {
        if (!loading.ignore_missing) return decoded.status();
        LogWarning("{}; reading the mesh without it", decoded.status().message());
        cache[key] = -1;
        return -1;
      }
      image = std::move(decoded).value();
    } else {  // raw BGRA texels, top row first
      image = Image(static_cast<int>(embedded->mWidth), static_cast<int>(embedded->mHeight), 4);
      for (size_t i = 0; i < static_cast<size_t>(embedded->mWidth) * embedded->mHeight; ++i) {
        const aiTexel& t = embedded->pcData[i];
        image.pixels[4 * i + 0] = t.r;
        image.pixels[4 * i + 1] = t.g;
        image.pixels[4 * i + 2] = t.b;
        image.pixels[4 * i + 3] = t.a;
      }
    }
    mesh.textures.push_back(std::move(image));
    cache[key] = static_cast<int>(mesh.textures.size()) - 1;
    return cache[key];
  }
  // Relative to the MTL's folder first (OBJ), then the model's; as written,
  // then percent-decoded. When nothing exists, the first candidate is
  // reported as missing.
  std::string relative = reference;
  std::replace(relative.begin(), relative.end(), '\\', '/');
  auto resolve = [&]() -> fs::path {
    for (const std::string& candidate : {relative, PercentDecode(relative)}) {
      for (const fs::path& dir : search_dirs) {
        const fs::path full =
            fs::path(candidate).is_absolute() ? fs::path(candidate) : dir / candidate;
        std::error_code error;
        if (fs::is_regular_file(full, error)) return full;
      }
    }
    return fs::path(relative).is_absolute() ? fs::path(relative) : search_dirs.front() / relative;
  };
  return LoadTextureFile(path, material_name, resolve(), loading, cache, mesh);
}

void DropUnusedMaterials(TriangleMesh& mesh);

StatusOr<LoadedGeometry> ReadWithAssimp(const fs::path& path, const TextureLoading& loading) {
  RouteAssimpLogOnce();
  const std::string name = path.string();
  Assimp::Importer importer;
  std::vector<std::string> opened;
  importer.SetIOHandler(new RecordingIOSystem(&opened));  // the importer owns it
  importer.SetPropertyBool(AI_CONFIG_IMPORT_NO_SKELETON_MESHES, true);
  const aiScene* scene = nullptr;
  try {
    scene = importer.ReadFile(name, aiProcess_Triangulate | aiProcess_JoinIdenticalVertices |
                                        aiProcess_ValidateDataStructure);
  } catch (const std::exception& error) {
    return DataLossError(fmt::format("{}: Assimp failed: {}", name, error.what()));
  }
  if (scene == nullptr) {
    return DataLossError(
        fmt::format("{}: cannot read the mesh: {}", name, importer.GetErrorString()));
  }
  if ((scene->mFlags & AI_SCENE_FLAGS_INCOMPLETE) != 0 && scene->mNumMeshes == 0) {
    return InvalidArgumentError(fmt::format("{}: is empty (no meshes in the scene)", name));
  }

  LoadedGeometry geometry;
  TriangleMesh& mesh = geometry.mesh;
  bool any_normals = false, any_uvs = false, any_colors = false;
  for (unsigned i = 0; i < scene->mNumMeshes; ++i) {
    any_normals |= scene->mMeshes[i]->HasNormals();
    any_uvs |= scene->mMeshes[i]->HasTextureCoords(0);
    any_colors |= scene->mMeshes[i]->HasVertexColors(0);
  }

  // Materials and their textures.
  std::vector<fs::path> search_dirs;
  for (const std::string& file : opened) {
    if (LowerExtension(file) == ".mtl") search_dirs.push_back(fs::path(file).parent_path());
  }
  search_dirs.push_back(path.parent_path());
  std::map<std::string, int> cache;
  for (unsigned i = 0; i < scene->mNumMaterials; ++i) {
    const aiMaterial& ai_material = *scene->mMaterials[i];
    Material material{.name = ai_material.GetName().C_Str()};
    aiColor4D color;
    if (material.name == AI_DEFAULT_MATERIAL_NAME) {
      material.base_color = Eigen::Vector3f::Ones();
    } else if (ai_material.Get(AI_MATKEY_BASE_COLOR, color) == AI_SUCCESS ||
               ai_material.Get(AI_MATKEY_COLOR_DIFFUSE, color) == AI_SUCCESS) {
      material.base_color = Eigen::Vector3f(color.r, color.g, color.b).cwiseMax(0.f).cwiseMin(1.f);
    }
    if (loading.load) {
      ASSIGN_OR_RETURN(material.texture, LoadAssimpTexture(path, *scene, ai_material, material.name,
                                                           search_dirs, loading, cache, mesh));
    }
    mesh.materials.push_back(std::move(material));
  }

  // Walk the node tree, applying each node's accumulated transform.
  std::function<void(const aiNode&, const Eigen::Matrix4d&)> visit =
      [&](const aiNode& node, const Eigen::Matrix4d& parent_from_node) {
        const Eigen::Matrix4d world_from_node = parent_from_node * ToEigen(node.mTransformation);
        const Eigen::Matrix3d linear = world_from_node.topLeftCorner<3, 3>();
        const Eigen::Matrix3d normal_matrix = linear.inverse().transpose();
        const bool mirrored = linear.determinant() < 0.0;
        for (unsigned k = 0; k < node.mNumMeshes; ++k) {
          const aiMesh& ai_mesh = *scene->mMeshes[node.mMeshes[k]];
          const int offset = static_cast<int>(mesh.positions.size());
          for (unsigned v = 0; v < ai_mesh.mNumVertices; ++v) {
            const aiVector3D& p = ai_mesh.mVertices[v];
            mesh.positions.push_back(
                (world_from_node * Eigen::Vector4d(p.x, p.y, p.z, 1.0)).head<3>());
            if (any_normals) {
              Eigen::Vector3f normal(0, 0, 1);
              if (ai_mesh.HasNormals()) {
                const aiVector3D& n = ai_mesh.mNormals[v];
                const Eigen::Vector3d transformed = normal_matrix * Eigen::Vector3d(n.x, n.y, n.z);
                if (transformed.norm() > 0) normal = transformed.normalized().cast<float>();
              }
              mesh.normals.push_back(normal);
            }
            if (any_uvs) {
              mesh.uvs.push_back(ai_mesh.HasTextureCoords(0)
                                     ? Eigen::Vector2f(ai_mesh.mTextureCoords[0][v].x,
                                                       ai_mesh.mTextureCoords[0][v].y)
                                     : Eigen::Vector2f(0, 0));
            }
            if (any_colors) {
              mesh.colors.push_back(ai_mesh.HasVertexColors(0)
                                        ? Eigen::Vector3f(ai_mesh.mColors[0][v].r,
                                                          ai_mesh.mColors[0][v].g,
                                                          ai_mesh.mColors[0][v].b)
                                              .cwiseMax(0.f)
                                              .cwiseMin(1.f)
                                        : Eigen::Vector3f(1, 1, 1));
            }
          }
          for (unsigned f = 0; f < ai_mesh.mNumFaces; ++f) {
            const aiFace& face = ai_mesh.mFaces[f];
            if (face.mNumIndices != 3) {
              ++geometry.dropped_primitives;
              continue;
            }
            const int a = offset + static_cast<int>(face.mIndices[0]);
            int b = offset + static_cast<int>(face.mIndices[1]);
            int c = offset + static_cast<int>(face.mIndices[2]);
            if (mirrored) std::swap(b, c);
            mesh.triangles.emplace_back(a, b, c);
            mesh.triangle_materials.push_back(static_cast<int>(ai_mesh.mMaterialIndex));
          }
        }
        for (unsigned c = 0; c < node.mNumChildren; ++c) visit(*node.mChildren[c], world_from_node);
      };
  if (scene->mRootNode != nullptr) visit(*scene->mRootNode, Eigen::Matrix4d::Identity());
  DropUnusedMaterials(mesh);
  if (geometry.dropped_primitives > 0) {
    LogDebug("{}: {} point and line primitives dropped", name, geometry.dropped_primitives);
  }
  return geometry;
}

// Removes materials no triangle uses (Assimp's glTF importer always appends
// a default material) and textures no material uses, re-indexing the rest.
void DropUnusedMaterials(TriangleMesh& mesh) {
  std::vector<int> material_map(mesh.materials.size(), -1);
  for (int m : mesh.triangle_materials) material_map[m] = 0;
  std::vector<Material> materials;
  for (size_t m = 0; m < mesh.materials.size(); ++m) {
    if (material_map[m] < 0) continue;
    material_map[m] = static_cast<int>(materials.size());
    materials.push_back(std::move(mesh.materials[m]));
  }
  for (int& m : mesh.triangle_materials) m = material_map[m];
  std::vector<int> texture_map(mesh.textures.size(), -1);
  std::vector<Image> textures;
  for (Material& material : materials) {
    if (material.texture < 0) continue;
    int& mapped = texture_map[material.texture];
    if (mapped < 0) {
      mapped = static_cast<int>(textures.size());
      textures.push_back(std::move(mesh.textures[material.texture]));
    }
    material.texture = mapped;
  }
  mesh.materials = std::move(materials);
  mesh.textures = std::move(textures);
}

// ---------------------------------------------------------------------------
// OBJ material libraries, checked before Assimp reads them: Assimp 5.2's MTL
// parser dereferences its current material, which is null until the first
// `newmtl`, so any statement before it (a `map_Kd`, a `Kd`) crashes the
// process. Our check is the one grammar rule that crash needs; the rest of the
// MTL stays Assimp's.

// The words after `mtllib` (Assimp takes the rest of the line as one name).
std::vector<std::string> ObjMaterialLibraries(std::string_view obj_text) {
  std::vector<std::string> names;
  size_t start = 0;
  while (start < obj_text.size()) {
    size_t end = obj_text.find('\n', start);
    if (end == std::string_view::npos) end = obj_text.size();
    std::string_view line = obj_text.substr(start, end - start);
    start = end + 1;
    while (!line.empty() && (line.front() == ' ' || line.front() == '\t')) line.remove_prefix(1);
    if (!line.starts_with("mtllib")) continue;
    line.remove_prefix(6);
    if (!line.empty() && line.front() != ' ' && line.front() != '\t') continue;
    while (!line.empty() && std::isspace(static_cast<unsigned char>(line.front())))
      line.remove_prefix(1);
    while (!line.empty() && std::isspace(static_cast<unsigned char>(line.back())))
      line.remove_suffix(1);
    if (!line.empty()) names.emplace_back(line);
  }
  return names;
}

// DATA_LOSS naming the MTL and its line when a statement comes before the
// first `newmtl`.
Status CheckMtlFile(const fs::path& mtl) {
  std::error_code error;
  if (!fs::is_regular_file(mtl, error)) return OkStatus();  // Assimp warns and goes on
  ASSIGN_OR_RETURN(const std::string text, ReadTextFile(mtl, "material library"));
  size_t start = 0;
  int line_number = 0;
  while (start < text.size()) {
    size_t end = text.find('\n', start);
    if (end == std::string::npos) end = text.size();
    std::string_view line = std::string_view(text).substr(start, end - start);
    start = end + 1;
    ++line_number;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    const std::vector<std::string_view> words = SplitWords(line);
    if (words.empty() || words[0].front() == '#') continue;
    if (words[0] == "newmtl") return OkStatus();
    return DataLossError(
        fmt::format("{}:{}: '{}' comes before the first 'newmtl' (no material to apply it to)",
                    mtl.string(), line_number, words[0]));
  }
  return OkStatus();
}

Status CheckObjMaterials(const fs::path& obj) {
  ASSIGN_OR_RETURN(const std::string text, ReadTextFile(obj, "mesh"));
  std::vector<fs::path> libraries;
  for (const std::string& name : ObjMaterialLibraries(text)) {
    libraries.push_back(obj.parent_path() / name);
  }
  // Assimp falls back to <obj stem>.mtl when a named library is missing.
  libraries.push_back(fs::path(obj).replace_extension(".mtl"));
  for (const fs::path& mtl : libraries) RETURN_IF_ERROR(CheckMtlFile(mtl));
  return OkStatus();
}

// ---------------------------------------------------------------------------
// Dispatch and the checks shared by the entry points.

// Whether the file starts with PLY's magic line ("ply" and a line end).
bool HasPlyMagic(const fs::path& path) {
  char head[5] = {};
  std::ifstream in(path, std::ios::binary);
  in.read(head, sizeof(head));
  const std::string_view text(head, static_cast<size_t>(in.gcount()));
  return text.starts_with("ply\n") || text.starts_with("ply\r\n");
}

// Refuses a file that no Assimp importer of its extension reads by content.
// Assimp 5.2 then tries every importer on the content, and one finding a
// stray "ply" in the first bytes crashes on what follows (a ".gltf" starting
// "plyindex...", fuzz_mesh_other): what the extension names is all we let it
// read. Assimp only checks content itself when several importers claim the
// extension (glTF 1 and 2 share .gltf and .glb); DATA_LOSS.
Status CheckAssimpReadsByExtension(const fs::path& path, const std::string& ext,
                                   Assimp::Importer& importer) {
  std::vector<Assimp::BaseImporter*> claiming;
  for (size_t i = 0; i < importer.GetImporterCount(); ++i) {
    Assimp::BaseImporter* candidate = importer.GetImporter(i);
    std::set<std::string> extensions;
    candidate->GetExtensionList(extensions);
    if (extensions.count(ext.substr(1)) > 0) claiming.push_back(candidate);
  }
  if (claiming.size() < 2) return OkStatus();  // Assimp takes the one importer's word
  for (Assimp::BaseImporter* candidate : claiming) {
    if (candidate->CanRead(path.string(), importer.GetIOHandler(), false)) return OkStatus();
  }
  return DataLossError(fmt::format(
      "{}: cannot read the mesh: the content is not {} (no Assimp reader of '{}' files accepts it)",
      path.string(), ext == ".glb" || ext == ".gltf" ? "glTF" : ext, ext));
}

// A GLB's header and chunk lengths against the file's size, before Assimp
// allocates what they claim (a 4 GB JSON chunk in a 300-byte file,
// fuzz_mesh_other). DATA_LOSS naming the file and the field.
Status CheckGlbLengths(const fs::path& path) {
  std::error_code error;
  const uintmax_t size = fs::file_size(path, error);
  if (error) return OkStatus();  // Assimp reports it
  std::ifstream in(path, std::ios::binary);
  uint32_t header[5] = {};  // magic, version, length, chunk 0 length, chunk 0 type
  in.read(reinterpret_cast<char*>(header), sizeof(header));
  if (in.gcount() < static_cast<std::streamsize>(sizeof(header)) || header[0] != 0x46546C67) {
    return OkStatus();  // not a GLB: Assimp says what it is not
  }
  if (header[2] > size) {
    return DataLossError(fmt::format("{}: the GLB header says {} bytes, but the file has {}",
                                     path.string(), header[2], size));
  }
  uint64_t at = 12;
  for (int chunk = 0; at + 8 <= size; ++chunk) {
    uint32_t chunk_header[2] = {};
    in.seekg(static_cast<std::streamoff>(at));
    in.read(reinterpret_cast<char*>(chunk_header), sizeof(chunk_header));
    if (in.gcount() < static_cast<std::streamsize>(sizeof(chunk_header))) break;
    if (at + 8 + chunk_header[0] > size) {
      return DataLossError(fmt::format("{}: GLB chunk {} says {} bytes, but only {} follow",
                                       path.string(), chunk, chunk_header[0], size - at - 8));
    }
    at += 8 + chunk_header[0];
  }
  return OkStatus();
}

StatusOr<LoadedGeometry> Load(const fs::path& path, const TextureLoading& loading) {
  RETURN_IF_ERROR(CheckRegularFile(path, "mesh"));
  const std::string ext = LowerExtension(path);
  // A PLY by content goes to our reader whatever its name: Assimp, finding
  // that a ".gltf" is no glTF, tries its other importers by content, and its
  // PLY importer crashes on a malformed binary PLY (fuzz_mesh_other).
  if (ext == ".ply" || HasPlyMagic(path)) return ReadPly(path, loading);
  Assimp::Importer importer;
  if (ext.empty() || !importer.IsExtensionSupported(ext)) {
    return InvalidArgumentError(fmt::format(
        "{}: unknown mesh format '{}'; use .ply, .obj, .gltf, .glb, .stl, .off, .fbx, .dae or "
        "another format Assimp reads",
        path.string(), ext));
  }
  if (ext == ".obj") RETURN_IF_ERROR(CheckObjMaterials(path));
  RETURN_IF_ERROR(CheckGlbLengths(path));  // by content: Assimp sniffs GLBs by any name
  RETURN_IF_ERROR(CheckAssimpReadsByExtension(path, ext, importer));
  return ReadWithAssimp(path, loading);
}

Status ApplyOptions(const fs::path& path, const MeshReadOptions& options, TriangleMesh& mesh) {
  if (options.flip_texture_v) {
    for (Eigen::Vector2f& uv : mesh.uvs) uv.y() = 1.0f - uv.y();
  }
  if (options.texture_path.empty()) return OkStatus();
  if (!mesh.has_uvs()) {
    return InvalidArgumentError(fmt::format(
        "{}: has no texture coordinates, so MeshReadOptions::texture_path = {} cannot be mapped",
        path.string(), options.texture_path.string()));
  }
  StatusOr<Image> texture = ReadImage(options.texture_path);
  if (!texture.ok()) {
    return texture.status().WithContext(
        fmt::format("{}: MeshReadOptions::texture_path", path.string()));
  }
  mesh.textures.clear();
  mesh.textures.push_back(std::move(texture).value());
  if (mesh.materials.empty()) {
    mesh.materials.push_back(Material{.name = "texture"});
    mesh.triangle_materials.clear();
  }
  for (Material& material : mesh.materials) {
    material.texture = 0;
    material.base_color = Eigen::Vector3f::Ones();
  }
  return OkStatus();
}

Status CheckMeshContent(const fs::path& path, const TriangleMesh& mesh) {
  const Status valid = mesh.Validate();
  if (!valid.ok()) return valid.WithContext(path.string());
  return OkStatus();
}

Status RequireTriangles(const fs::path& path, const TriangleMesh& mesh) {
  if (!mesh.triangles.empty()) return OkStatus();
  if (mesh.positions.empty()) {
    return InvalidArgumentError(fmt::format("{}: is empty (no vertices, no faces)", path.string()));
  }
  return InvalidArgumentError(fmt::format(
      "{}: is a point cloud ({} points, no faces), not a mesh; read it with ReadPointCloud",
      path.string(), mesh.positions.size()));
}

PointCloud ToPointCloud(TriangleMesh&& mesh) {
  return PointCloud{.positions = std::move(mesh.positions),
                    .normals = std::move(mesh.normals),
                    .colors = std::move(mesh.colors)};
}

StatusOr<PointCloud> FinishPointCloud(const fs::path& path, TriangleMesh&& mesh) {
  if (mesh.positions.empty()) {
    return InvalidArgumentError(fmt::format("{}: is empty (no points)", path.string()));
  }
  PointCloud cloud = ToPointCloud(std::move(mesh));
  const Status valid = cloud.Validate();
  if (!valid.ok()) return valid.WithContext(path.string());
  return cloud;
}

// ---------------------------------------------------------------------------
// PLY writer.

class PlyWriter {
 public:
  explicit PlyWriter(bool binary) : binary_(binary) {}

  template <typename T>
  void Binary(T value) {
    static_assert(std::endian::native == std::endian::little, "PLY writer assumes little endian");
    const auto raw = std::bit_cast<std::array<char, sizeof(T)>>(value);
    out_.append(raw.data(), raw.size());
  }
  void Double(double value) {
    if (binary_) return Binary(value);
    fmt::format_to(std::back_inserter(out_), "{} ", value);  // shortest exact form
  }
  void Float(float value) {
    if (binary_) return Binary(value);
    fmt::format_to(std::back_inserter(out_), "{} ", value);
  }
  void Uchar(uint8_t value) {
    if (binary_) return Binary(value);
    fmt::format_to(std::back_inserter(out_), "{} ", value);
  }
  void Int(int32_t value) {
    if (binary_) return Binary(value);
    fmt::format_to(std::back_inserter(out_), "{} ", value);
  }
  void EndLine() {
    if (binary_) return;
    out_.back() = '\n';
  }
  std::string& text() { return out_; }

 private:
  bool binary_;
  std::string out_;
};

uint8_t ColorByte(float c) {
  return static_cast<uint8_t>(std::lround(std::clamp(c, 0.0f, 1.0f) * 255.0f));
}

Status WritePlyImpl(const fs::path& path, const PlyWriteOptions& options,
                    const std::vector<Eigen::Vector3d>& positions,
                    const std::vector<Eigen::Vector3f>& normals,
                    const std::vector<Eigen::Vector3f>& colors,
                    const std::vector<Eigen::Vector2f>& uvs,
                    const std::vector<Eigen::Vector3i>* triangles) {
  const std::string name = path.string();
  const fs::path parent = path.parent_path();
  if (!parent.empty() && !fs::is_directory(parent)) {
    return NotFoundError(fmt::format("{}: folder {} does not exist", name, parent.string()));
  }
  PlyWriter writer(options.binary);
  std::string& out = writer.text();
  out += fmt::format("ply\nformat {} 1.0\ncomment written by scanplan\n",
                     options.binary ? "binary_little_endian" : "ascii");
  for (const std::string& comment : options.comments) out += "comment " + comment + "\n";
  out += fmt::format("element vertex {}\n", positions.size());
  out += "property double x\nproperty double y\nproperty double z\n";
  if (!normals.empty()) out += "property float nx\nproperty float ny\nproperty float nz\n";
  if (!colors.empty()) out += "property uchar red\nproperty uchar green\nproperty uchar blue\n";
  if (!uvs.empty()) out += "property float texture_u\nproperty float texture_v\n";
  if (triangles != nullptr) {
    out +=
        fmt::format("element face {}\nproperty list uchar int vertex_indices\n", triangles->size());
  }
  out += "end_header\n";
  out.reserve(out.size() + positions.size() * 48 + (triangles ? triangles->size() * 13 : 0));
  for (size_t i = 0; i < positions.size(); ++i) {
    for (int k = 0; k < 3; ++k) writer.Double(positions[i][k]);
    if (!normals.empty()) {
      for (int k = 0; k < 3; ++k) writer.Float(normals[i][k]);
    }
    if (!colors.empty()) {
      for (int k = 0; k < 3; ++k) writer.Uchar(ColorByte(colors[i][k]));
    }
    if (!uvs.empty()) {
      for (int k = 0; k < 2; ++k) writer.Float(uvs[i][k]);
    }
    writer.EndLine();
  }
  if (triangles != nullptr) {
    for (const Eigen::Vector3i& t : *triangles) {
      writer.Uchar(3);
      for (int k = 0; k < 3; ++k) writer.Int(t[k]);
      writer.EndLine();
    }
  }
  std::ofstream file(path, std::ios::binary | std::ios::trunc);
  file.write(out.data(), static_cast<std::streamsize>(out.size()));
  file.close();
  if (!file) return FailedPreconditionError(fmt::format("{}: cannot write the file", name));
  return OkStatus();
}

}  // namespace

Status MeshReadOptions::Check() const {
  std::error_code error;
  if (!texture_path.empty() && fs::is_directory(texture_path, error)) {
    return InvalidArgumentError(
        fmt::format("MeshReadOptions::texture_path = {} is a folder; expected an image file",
                    texture_path.string()));
  }
  if (skip_textures && !texture_path.empty()) {
    return InvalidArgumentError(
        fmt::format("MeshReadOptions::skip_textures = true with texture_path = {}: choose one",
                    texture_path.string()));
  }
  return OkStatus();
}

Status PlyWriteOptions::Check() const {
  for (size_t i = 0; i < comments.size(); ++i) {
    if (comments[i].find_first_of("\r\n") != std::string::npos) {
      return InvalidArgumentError(fmt::format(
          "PlyWriteOptions::comments[{}] = '{}' holds a line break; one line per comment", i,
          comments[i]));
    }
  }
  return OkStatus();
}

StatusOr<TriangleMesh> ReadMesh(const fs::path& path, const MeshReadOptions& options) {
  RETURN_IF_ERROR(options.Check());
  ASSIGN_OR_RETURN(
      LoadedGeometry geometry,
      Load(path, TextureLoading{.load = options.texture_path.empty() && !options.skip_textures,
                                .ignore_missing = options.ignore_missing_textures}));
  RETURN_IF_ERROR(RequireTriangles(path, geometry.mesh));
  RETURN_IF_ERROR(CheckMeshContent(path, geometry.mesh));
  RETURN_IF_ERROR(ApplyOptions(path, options, geometry.mesh));
  return std::move(geometry.mesh);
}

StatusOr<PointCloud> ReadPointCloud(const fs::path& path) {
  ASSIGN_OR_RETURN(LoadedGeometry geometry, Load(path, TextureLoading{.load = false}));
  return FinishPointCloud(path, std::move(geometry.mesh));
}

StatusOr<std::variant<TriangleMesh, PointCloud>> ReadMeshOrPointCloud(
    const fs::path& path, const MeshReadOptions& options) {
  RETURN_IF_ERROR(options.Check());
  ASSIGN_OR_RETURN(
      LoadedGeometry geometry,
      Load(path, TextureLoading{.load = options.texture_path.empty() && !options.skip_textures,
                                .ignore_missing = options.ignore_missing_textures}));
  if (geometry.mesh.triangles.empty()) {
    ASSIGN_OR_RETURN(PointCloud cloud, FinishPointCloud(path, std::move(geometry.mesh)));
    return std::variant<TriangleMesh, PointCloud>(std::move(cloud));
  }
  RETURN_IF_ERROR(CheckMeshContent(path, geometry.mesh));
  RETURN_IF_ERROR(ApplyOptions(path, options, geometry.mesh));
  return std::variant<TriangleMesh, PointCloud>(std::move(geometry.mesh));
}

Status WritePly(const TriangleMesh& mesh, const fs::path& path, const PlyWriteOptions& options) {
  RETURN_IF_ERROR(options.Check());
  const Status valid = mesh.Validate();
  if (!valid.ok()) return valid.WithContext(fmt::format("writing {}", path.string()));
  return WritePlyImpl(path, options, mesh.positions, mesh.normals, mesh.colors, mesh.uvs,
                      &mesh.triangles);
}

Status WritePly(const PointCloud& cloud, const fs::path& path, const PlyWriteOptions& options) {
  RETURN_IF_ERROR(options.Check());
  const Status valid = cloud.Validate();
  if (!valid.ok()) return valid.WithContext(fmt::format("writing {}", path.string()));
  return WritePlyImpl(path, options, cloud.positions, cloud.normals, cloud.colors, {}, nullptr);
}

}  // namespace scanplan
