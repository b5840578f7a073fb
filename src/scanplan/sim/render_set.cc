#include "scanplan/sim/render_set.h"

#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <set>
#include <string>
#include <system_error>
#include <utility>

#include "scanplan/io/image_io.h"
#include "scanplan/util/file_util.h"
#include "scanplan/util/timer.h"

namespace scanplan {
namespace {

namespace fs = std::filesystem;

// "(x, y, z)" for messages, rounded to micrometres (so a pose read back
// from text shows 0, not -1.1e-13); + 0.0 turns -0 into 0.
std::string PointString(const Eigen::Vector3d& p) {
  const auto round = [](double v) { return std::round(v * 1e6) / 1e6 + 0.0; };
  return fmt::format("({:.6g}, {:.6g}, {:.6g})", round(p.x()), round(p.y()), round(p.z()));
}

std::string ViewLabel(size_t index, const std::string& name) {
  return fmt::format("view {} '{}'", index + 1, name);
}

// `name` with the extension of `format` ("jpg" / "png"), replacing another.
std::string NameWithFormat(const std::string& name, const std::string& format) {
  const std::string extension = LowerExtension(name);
  if (format == "jpg" && (extension == ".jpg" || extension == ".jpeg")) return name;
  if (format == "png" && extension == ".png") return name;
  return fs::path(name).replace_extension("." + format).string();
}

// Directions of the parity vote (normalised at use): fixed, spread over the
// sphere, none along an axis, so no ray runs along the faces of
// axis-aligned boxes.
constexpr double kParityDirections[7][3] = {{0.2871, 0.5137, 0.8087},    {-0.6213, 0.2719, 0.7348},
                                            {0.1532, -0.7411, 0.6537},   {0.8127, 0.3412, -0.4723},
                                            {-0.4519, -0.5873, -0.6714}, {0.6658, -0.6031, 0.4394},
                                            {-0.7723, 0.4618, -0.4362}};

// Parity vote: a point inside a closed surface crosses it an odd number of
// times along any ray; true when most directions say odd.
bool ParitySaysInside(const RayCaster& caster, const Eigen::Vector3d& point) {
  const double epsilon = caster.surface_epsilon_m();
  int odd = 0;
  for (const auto& xyz : kParityDirections) {
    const Eigen::Vector3d direction = Eigen::Vector3d(xyz[0], xyz[1], xyz[2]).normalized();
    int crossings = 0;
    double t_min = 0.0;
    for (int guard = 0; guard < 100000; ++guard) {
      const RayHit hit = caster.Intersect(point, direction, t_min);
      if (!hit.hit) break;
      ++crossings;
      t_min = hit.distance + epsilon;
    }
    odd += crossings % 2;
  }
  return odd > static_cast<int>(std::size(kParityDirections)) / 2;
}

// Closest-point test: the nearest surface point's outward normal points
// away from `point`.
bool NormalSaysInside(const RayCaster& caster, const TriangleMesh& mesh,
                      const Eigen::Vector3d& point) {
  const ClosestPointResult closest = caster.ClosestPoint(point);
  if (!closest.found || closest.distance <= 0.0) return false;
  return mesh.TriangleCross(closest.triangle).dot(point - closest.point) < 0.0;
}

bool HasWhitespace(const std::string& s) {
  return std::any_of(s.begin(), s.end(), [](unsigned char c) { return std::isspace(c); });
}

}  // namespace

Status RenderSetOptions::Check() const {
  if (image_format != "jpg" && image_format != "png") {
    return InvalidArgumentError(
        fmt::format("RenderSetOptions::image_format = '{}': must be 'jpg' or 'png'", image_format));
  }
  if (jpeg_quality < 1 || jpeg_quality > 100) {
    return InvalidArgumentError(
        fmt::format("RenderSetOptions::jpeg_quality = {}: must be in [1, 100]", jpeg_quality));
  }
  if (!std::isfinite(min_clearance_m) || min_clearance_m < 0.0) {
    return InvalidArgumentError(fmt::format(
        "RenderSetOptions::min_clearance_m = {}: must be finite and >= 0", min_clearance_m));
  }
  if (std::isnan(max_distance_diagonals) || max_distance_diagonals <= 0.0) {
    return InvalidArgumentError(fmt::format(
        "RenderSetOptions::max_distance_diagonals = {}: must be > 0 (+inf disables the check)",
        max_distance_diagonals));
  }
  return OkStatus();
}

StatusOr<RenderSetResult> RenderSet(const Renderer& renderer, const std::vector<RenderView>& views,
                                    const fs::path& out_dir, const RenderSetOptions& options,
                                    const ProgressCallback& progress) {
  RETURN_IF_ERROR(options.Check());
  if (views.empty()) return InvalidArgumentError("RenderSet: no views to render");
  Timer timer;
  const RayCaster& caster = renderer.ray_caster();
  const Eigen::AlignedBox3d& box = caster.bounding_box();
  const double diagonal = box.diagonal().norm();

  // Check every view before rendering any.
  std::vector<std::string> names(views.size());
  std::set<std::string> seen;
  for (size_t k = 0; k < views.size(); ++k) {
    const RenderView& view = views[k];
    const std::string label = ViewLabel(k, view.name);
    if (view.name.empty() || HasWhitespace(view.name) || fs::path(view.name).is_absolute()) {
      return InvalidArgumentError(fmt::format(
          "RenderSet: {}: the image name must be a non-empty relative path without whitespace",
          label));
    }
    for (const fs::path& part : fs::path(view.name)) {
      if (part == "..") {
        return InvalidArgumentError(fmt::format(
            "RenderSet: {}: the image name must stay inside the images folder (no '..')", label));
      }
    }
    names[k] = NameWithFormat(view.name, options.image_format);
    if (!seen.insert(names[k]).second) {
      return InvalidArgumentError(fmt::format(
          "RenderSet: {}: image name '{}' is used by an earlier view", label, names[k]));
    }
    if (Status status = view.camera.Validate(); !status.ok()) {
      return status.WithContext(fmt::format("RenderSet: {}", label));
    }
    const Rigid3d& pose = view.cam_from_world;
    if (!pose.rotation.coeffs().allFinite() || !pose.translation.allFinite() ||
        std::abs(pose.rotation.norm() - 1.0) > 1e-3) {
      return InvalidArgumentError(
          fmt::format("RenderSet: {}: the pose must be finite with a unit quaternion (|q| = {})",
                      label, pose.rotation.norm()));
    }
    const Eigen::Vector3d center = CameraCenter(pose);
    const double outside_m = box.exteriorDistance(center);
    if (outside_m > options.max_distance_diagonals * diagonal) {
      return InvalidArgumentError(fmt::format(
          "RenderSet: {}: camera centre {} is {:.6g} m from the scene's "
          "bounding box, more than RenderSetOptions::max_distance_diagonals = {} times its "
          "diagonal ({:.6g} m); are the cameras and the scene in the same frame and units?",
          label, PointString(center), outside_m, options.max_distance_diagonals, diagonal));
    }
    if (options.min_clearance_m > 0.0) {
      const ClosestPointResult closest = caster.ClosestPoint(center, options.min_clearance_m);
      if (closest.found) {
        return InvalidArgumentError(
            fmt::format("RenderSet: {}: camera centre {} is {:.6g} m from the scene "
                        "surface, closer than RenderSetOptions::min_clearance_m = {}",
                        label, PointString(center), closest.distance, options.min_clearance_m));
      }
    }
    if (options.refuse_inside_views && ParitySaysInside(caster, center) &&
        NormalSaysInside(caster, renderer.scene(), center)) {
      return InvalidArgumentError(fmt::format(
          "RenderSet: {}: camera centre {} is inside a closed solid of the scene; move the "
          "view out of the geometry",
          label, PointString(center)));
    }
  }

  ProgressTracker tracker(progress, "rendering", views.size());
  RenderSetResult result;
  double render_seconds = 0.0;
  double megapixels = 0.0;
  for (size_t k = 0; k < views.size(); ++k) {
    const RenderView& view = views[k];
    Timer render_timer;
    const Renderer::Output output =
        renderer.Render(view.camera, view.cam_from_world, options.write_depth);
    render_seconds += render_timer.ElapsedSeconds();
    megapixels += 1e-6 * view.camera.width * view.camera.height;
    RETURN_IF_ERROR(
        WriteImageAtomically(output.image, out_dir / "images" / names[k], options.jpeg_quality));
    if (options.write_depth) {
      RETURN_IF_ERROR(WriteColmapDepthMap(out_dir / "depth" / (names[k] + ".bin"),
                                          view.camera.width, view.camera.height, output.depth_m));
    }
    ++result.images_written;
    if (!tracker.Advance() && k + 1 < views.size()) {
      return CancelledError(
          fmt::format("RenderSet: cancelled after {} of {} views", k + 1, views.size()));
    }
  }

  ColmapModel model;
  for (size_t k = 0; k < views.size(); ++k) {
    const Camera& camera = views[k].camera;
    uint32_t camera_id = 0;
    for (const auto& [id, existing] : model.cameras) {
      if (existing.model == camera.model && existing.width == camera.width &&
          existing.height == camera.height && existing.params == camera.params) {
        camera_id = id;
        break;
      }
    }
    if (camera_id == 0) {
      camera_id = static_cast<uint32_t>(model.cameras.size() + 1);
      RETURN_IF_ERROR(model.AddCamera(camera_id, camera));
    }
    RETURN_IF_ERROR(model.AddImage(ColmapImage{.image_id = static_cast<uint32_t>(k + 1),
                                               .name = names[k],
                                               .camera_id = camera_id,
                                               .cam_from_world = views[k].cam_from_world}));
  }
  RETURN_IF_ERROR(WriteColmapModel(model, out_dir / "sparse", ColmapFormat::kText));

  result.seconds = timer.ElapsedSeconds();
  result.megapixels_per_second = render_seconds > 0.0 ? megapixels / render_seconds : 0.0;
  return result;
}

StatusOr<std::vector<RenderView>> ViewsFromColmapModel(const ColmapModel& model) {
  std::vector<RenderView> views;
  views.reserve(model.images.size());
  for (const auto& [id, image] : model.images) {
    const Camera* camera = model.FindCamera(image.camera_id);
    if (camera == nullptr) {
      return InvalidArgumentError(
          fmt::format("image {} '{}' uses camera {}, which the model does not have", id, image.name,
                      image.camera_id));
    }
    views.push_back(
        RenderView{.name = image.name,
                   .camera = *camera,
                   .cam_from_world = Rigid3d{.rotation = image.cam_from_world.rotation.normalized(),
                                             .translation = image.cam_from_world.translation}});
  }
  return views;
}

Status WriteColmapDepthMap(const fs::path& path, int width, int height,
                           const std::vector<float>& depth_m) {
  if (width <= 0 || height <= 0 ||
      depth_m.size() != static_cast<size_t>(width) * static_cast<size_t>(height)) {
    return InvalidArgumentError(fmt::format("{}: depth map of {}x{} pixels needs {} values, got {}",
                                            path.string(), width, height,
                                            static_cast<int64_t>(width) * height, depth_m.size()));
  }
  std::string content = fmt::format("{}&{}&1&", width, height);
  const size_t header = content.size();
  content.resize(header + depth_m.size() * sizeof(float));
  char* out = content.data() + header;
  for (size_t i = 0; i < depth_m.size(); ++i) {
    uint32_t bits = std::bit_cast<uint32_t>(depth_m[i]);
    if constexpr (std::endian::native == std::endian::big) bits = __builtin_bswap32(bits);
    std::memcpy(out + 4 * i, &bits, 4);
  }
  return WriteFileAtomically(path, content);
}

StatusOr<ColmapDepthMap> ReadColmapDepthMap(const fs::path& path) {
  ASSIGN_OR_RETURN(const std::vector<uint8_t> bytes, ReadFileBytes(path, "depth map"));
  // Header: three decimal integers, each followed by '&'.
  std::array<int64_t, 3> fields{};
  size_t pos = 0;
  for (int f = 0; f < 3; ++f) {
    int64_t value = 0;
    size_t digits = 0;
    while (pos < bytes.size() && std::isdigit(bytes[pos]) && digits < 10) {
      value = 10 * value + (bytes[pos] - '0');
      ++pos;
      ++digits;
    }
    if (digits == 0 || pos >= bytes.size() || bytes[pos] != '&') {
      return DataLossError(fmt::format(
          "{}: not a COLMAP depth map: expected the header '<width>&<height>&<channels>&', "
          "field {} is malformed",
          path.string(), f + 1));
    }
    ++pos;
    fields[f] = value;
  }
  if (fields[2] != 1 || fields[0] <= 0 || fields[1] <= 0 ||
      fields[0] > std::numeric_limits<int>::max() || fields[1] > std::numeric_limits<int>::max()) {
    return DataLossError(fmt::format(
        "{}: COLMAP depth map header says {}x{} with {} channels; expected positive sizes and 1 "
        "channel",
        path.string(), fields[0], fields[1], fields[2]));
  }
  const auto count = static_cast<size_t>(fields[0]) * static_cast<size_t>(fields[1]);
  const size_t payload = bytes.size() - pos;
  if (payload != count * sizeof(float)) {
    return DataLossError(fmt::format(
        "{}: COLMAP depth map of {}x{} needs {} bytes of float32 after the header, the file "
        "has {}",
        path.string(), fields[0], fields[1], count * sizeof(float), payload));
  }
  ColmapDepthMap map{.width = static_cast<int>(fields[0]), .height = static_cast<int>(fields[1])};
  map.depth_m.resize(count);
  for (size_t i = 0; i < count; ++i) {
    uint32_t bits;
    std::memcpy(&bits, &bytes[pos + 4 * i], 4);
    if constexpr (std::endian::native == std::endian::big) bits = __builtin_bswap32(bits);
    map.depth_m[i] = std::bit_cast<float>(bits);
  }
  return map;
}

}  // namespace scanplan
