#include "scanplan/io/json_fields.h"

#include <fmt/format.h>

#include <vector>

namespace scanplan {

using nlohmann::ordered_json;

ordered_json CameraToJson(const Camera& camera) {
  return ordered_json{{"model", CameraModelName(camera.model)},
                      {"width", camera.width},
                      {"height", camera.height},
                      {"params", camera.params}};
}

StatusOr<Camera> CameraFromJson(const ordered_json& json, const std::string& path,
                                std::string_view source) {
  FieldReader reader(json, path, source);
  const std::string model_name = reader.String("model", "");
  const int width = reader.Int("width", 0);
  const int height = reader.Int("height", 0);
  RETURN_IF_ERROR(reader.status());
  std::vector<double> params;
  const ordered_json params_json = json.value("params", ordered_json::array());
  if (!params_json.is_array()) {
    return InvalidArgumentError(fmt::format("{}: {}.params must be an array", source, path));
  }
  for (const ordered_json& p : params_json) {
    if (!p.is_number()) {
      return InvalidArgumentError(fmt::format("{}: {}.params must be numbers", source, path));
    }
    params.push_back(p.get<double>());
  }
  const CameraModelId model = CameraModelFromName(model_name);
  if (model == CameraModelId::kInvalid) {
    return InvalidArgumentError(fmt::format("{}: {}.model \"{}\" is not a supported COLMAP model",
                                            source, path, model_name));
  }
  StatusOr<Camera> created = Camera::Create(model, width, height, std::move(params));
  if (!created.ok()) return created.status().WithContext(fmt::format("{}: {}", source, path));
  return created;
}

}  // namespace scanplan
