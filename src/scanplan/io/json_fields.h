#pragma once

// Reading and writing the project's JSON files (missions, views): a field
// reader that names the JSON path of the first bad field, and the JSON of
// the shared types (vectors, cameras).

#include <fmt/format.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <initializer_list>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <utility>

#include "scanplan/geometry/camera.h"
#include "scanplan/util/status.h"

namespace scanplan {

// The JSON text of `json` (`indent` as nlohmann's dump: -1 = one line). Bytes
// that are not UTF-8 (a file name from a Latin-1 file system, a TSPLIB NAME)
// become U+FFFD instead of throwing: JSON holds UTF-8 only, and a name is no
// reason to lose a mission or a report.
template <typename Json>
std::string JsonText(const Json& json, int indent = -1) {
  return json.dump(indent, ' ', false, Json::error_handler_t::replace);
}

// Reads fields of one JSON object, remembering the first error with the JSON
// path of the field, so a parser reads straight through and reports once:
// status() is "<source>: <path> <what is wrong>" (INVALID_ARGUMENT).
class FieldReader {
 public:
  // `source` (the file, for messages) is copied: callers pass temporaries.
  FieldReader(const nlohmann::ordered_json& object, std::string path, std::string_view source)
      : object_(object), path_(std::move(path)), source_(source) {
    if (!object_.is_object()) Fail(path_, "must be an object");
  }

  bool Has(const char* key) const {
    return object_.is_object() && object_.contains(key) && !object_.at(key).is_null();
  }

  double Number(const char* key, std::optional<double> fallback = std::nullopt) {
    if (!Has(key)) {
      if (fallback) return *fallback;
      Fail(Path(key), "is missing");
      return 0.0;
    }
    const nlohmann::ordered_json& value = object_.at(key);
    if (!value.is_number()) {
      Fail(Path(key), fmt::format("must be a number, not {}", value.dump()));
      return 0.0;
    }
    const double number = value.get<double>();
    if (!std::isfinite(number)) Fail(Path(key), "must be finite");
    return number;
  }

  bool Bool(const char* key, bool fallback) {
    if (!Has(key)) return fallback;
    const nlohmann::ordered_json& value = object_.at(key);
    if (!value.is_boolean()) {
      Fail(Path(key), fmt::format("must be true or false, not {}", value.dump()));
      return fallback;
    }
    return value.get<bool>();
  }

  int Int(const char* key, int fallback) {
    if (!Has(key)) return fallback;
    const nlohmann::ordered_json& value = object_.at(key);
    if (!value.is_number_integer()) {
      Fail(Path(key), fmt::format("must be an integer, not {}", value.dump()));
      return fallback;
    }
    return value.get<int>();
  }

  std::string String(const char* key, std::string fallback) {
    if (!Has(key)) return fallback;
    const nlohmann::ordered_json& value = object_.at(key);
    if (!value.is_string()) {
      Fail(Path(key), fmt::format("must be a string, not {}", value.dump()));
      return fallback;
    }
    return value.get<std::string>();
  }

  Eigen::Vector3d Vector3(const char* key) {
    if (!Has(key)) {
      Fail(Path(key), "is missing");
      return Eigen::Vector3d::Zero();
    }
    const nlohmann::ordered_json& value = object_.at(key);
    if (!value.is_array() || value.size() != 3 || !value[0].is_number() || !value[1].is_number() ||
        !value[2].is_number()) {
      Fail(Path(key), fmt::format("must be [x, y, z], not {}", value.dump()));
      return Eigen::Vector3d::Zero();
    }
    const Eigen::Vector3d v(value[0].get<double>(), value[1].get<double>(), value[2].get<double>());
    if (!v.allFinite()) Fail(Path(key), "must be finite");
    return v;
  }

  // A number or null (nullopt); missing fails.
  std::optional<double> NumberOrNull(const char* key) {
    if (object_.is_object() && object_.contains(key) && object_.at(key).is_null()) {
      return std::nullopt;
    }
    return Number(key);
  }

  // A non-negative integer up to 2^64 - 1; missing fails.
  uint64_t UInt64(const char* key) {
    if (!Has(key)) {
      Fail(Path(key), "is missing");
      return 0;
    }
    const nlohmann::ordered_json& value = object_.at(key);
    if (!value.is_number_unsigned()) {
      Fail(Path(key), fmt::format("must be a non-negative integer, not {}", value.dump()));
      return 0;
    }
    return value.get<uint64_t>();
  }

  // Fails naming the first key of the object not in `known` (a misspelt
  // field, or a file from a newer version).
  void RejectUnknown(std::initializer_list<std::string_view> known) {
    if (!object_.is_object()) return;
    for (const auto& [key, value] : object_.items()) {
      if (std::find(known.begin(), known.end(), key) == known.end()) {
        Fail(Path(key.c_str()), "is not a known field");
        return;
      }
    }
  }

  const nlohmann::ordered_json& Child(const char* key) const { return object_.at(key); }
  std::string Path(const char* key) const { return path_.empty() ? key : path_ + "." + key; }

  void Fail(const std::string& path, const std::string& what) {
    if (status_.ok()) {
      status_ = InvalidArgumentError(fmt::format("{}: {} {}", source_, path, what));
    }
  }
  const Status& status() const { return status_; }

 private:
  const nlohmann::ordered_json& object_;
  std::string path_;
  std::string source_;
  Status status_;
};

// The value, or null when unset.
inline nlohmann::ordered_json OptionalJson(const std::optional<double>& value) {
  return value ? nlohmann::ordered_json(*value) : nlohmann::ordered_json(nullptr);
}

// [x, y, z].
inline nlohmann::ordered_json Vec3Json(const Eigen::Vector3d& v) {
  return nlohmann::ordered_json::array({v.x(), v.y(), v.z()});
}

// {"model": "PINHOLE", "width": .., "height": .., "params": [..]}.
nlohmann::ordered_json CameraToJson(const Camera& camera);
// The camera of CameraToJson's form at JSON path `path` of `source`;
// INVALID_ARGUMENT naming "<source>: <path>.<field>" for a missing or bad
// field, an unknown model or parameters the model rejects.
StatusOr<Camera> CameraFromJson(const nlohmann::ordered_json& json, const std::string& path,
                                std::string_view source);

}  // namespace scanplan
