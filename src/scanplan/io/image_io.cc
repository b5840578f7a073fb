#include "scanplan/io/image_io.h"

#include <fmt/format.h>
#include <fmt/std.h>

#include <algorithm>
#include <cctype>
#include <exiv2/exiv2.hpp>
#include <fstream>
#include <limits>
#include <memory>
#include <system_error>

// stb is compiled here, and only here, with static linkage so that no other
// library's copy (Debian also ships libstb.so) can clash with it. mesh_io and
// others decode through DecodeImage().
#define STB_IMAGE_STATIC
#define STB_IMAGE_IMPLEMENTATION
#define STBI_WRITE_NO_STDIO
#define STB_IMAGE_WRITE_STATIC
#define STB_IMAGE_WRITE_IMPLEMENTATION
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wunused-function"
#include <stb/stb_image.h>
#include <stb/stb_image_write.h>
#pragma GCC diagnostic pop

namespace scanplan {
namespace fs = std::filesystem;

namespace {

// The largest image decoded: 200 million pixels (a 150 MP sensor has 151
// million), so a 30-byte header cannot ask for gigabytes.
constexpr int64_t kMaxImagePixels = 200'000'000;

// stb_image 2.27 (Debian 12) does not check that a JPEG Huffman table (DHT)
// declares at most 256 codes and writes past its 257-entry table when one
// declares more (fuzz_exif found it; 2.28 checks). Every DHT segment of a
// JPEG is checked here before stb sees the file: the markers up to the first
// scan for `header_only` (what stbi_info reads), else the whole file,
// scanning the entropy-coded data for the markers between progressive scans.
Status CheckJpegHuffmanTables(const uint8_t* data, size_t size, std::string_view name,
                              bool header_only) {
  // stb finds the start-of-image marker after any 0xFF fill bytes.
  size_t at = 0;
  while (at < size && data[at] == 0xFF) ++at;
  if (at == 0 || at >= size || data[at] != 0xD8) return OkStatus();  // not a JPEG
  ++at;
  while (at + 1 < size) {
    if (data[at] != 0xFF) {  // entropy-coded data: find the next marker
      ++at;
      continue;
    }
    const uint8_t marker = data[at + 1];
    if (marker == 0xFF) {  // fill byte
      ++at;
      continue;
    }
    at += 2;
    if (marker == 0x00 || marker == 0x01 || (marker >= 0xD0 && marker <= 0xD8)) continue;
    if (marker == 0xD9) break;  // end of image
    if (at + 2 > size) break;
    const size_t length = (size_t{data[at]} << 8) | data[at + 1];
    if (length < 2) break;  // stb reports it
    if (marker == 0xC4) {
      // As stb reads it: table after table while the segment's length is not
      // used up, each table's 16 counts read even past the segment's end (and
      // past the file's end as zeros), the table built before the length is
      // checked.
      size_t t = at + 2;
      long remaining = static_cast<long>(length) - 2;
      while (remaining > 0) {
        size_t codes = 0;
        for (size_t i = t + 1; i <= t + 16; ++i) codes += i < size ? data[i] : 0;
        if (codes > 256) {
          return DataLossError(fmt::format(
              "{}: a JPEG Huffman table (DHT) declares {} codes, more than 256: a corrupt file",
              name, codes));
        }
        t += 17 + codes;
        remaining -= static_cast<long>(17 + codes);
      }
      if (remaining != 0) break;  // stb stops here: "bad DHT header"
    }
    if (at + length > size) break;  // truncated: stb reports it
    at += length;
    if (marker == 0xDA && header_only) break;  // start of scan: stbi_info stops before
  }
  return OkStatus();
}

}  // namespace

StatusOr<Image> DecodeImage(const uint8_t* data, size_t size, std::string_view name) {
  if (size == 0) return DataLossError(fmt::format("{}: is empty (0 bytes), not an image", name));
  if (size > static_cast<size_t>(std::numeric_limits<int>::max())) {
    return InvalidArgumentError(fmt::format("{}: {} bytes is too large to decode", name, size));
  }
  RETURN_IF_ERROR(CheckJpegHuffmanTables(data, size, name, /*header_only=*/false));
  int width = 0, height = 0, channels = 0;
  const int length = static_cast<int>(size);
  if (!stbi_info_from_memory(data, length, &width, &height, &channels)) {
    return DataLossError(fmt::format("{}: cannot decode image: {}", name, stbi_failure_reason()));
  }
  if (int64_t{width} * height > kMaxImagePixels) {
    return DataLossError(fmt::format("{}: {} x {} pixels is more than the {} million decoded", name,
                                     width, height, kMaxImagePixels / 1'000'000));
  }
  // Grey+alpha has no Image layout of its own: widen it to RGBA.
  const int wanted = channels == 2 ? 4 : channels;
  std::unique_ptr<stbi_uc, void (*)(void*)> pixels(
      stbi_load_from_memory(data, length, &width, &height, &channels, wanted), stbi_image_free);
  if (!pixels) {
    return DataLossError(fmt::format("{}: cannot decode image: {}", name, stbi_failure_reason()));
  }
  Image image;
  image.width = width;
  image.height = height;
  image.channels = wanted;
  image.pixels.assign(pixels.get(), pixels.get() + static_cast<size_t>(width) * height * wanted);
  return image;
}

StatusOr<Image> ReadImage(const fs::path& path) {
  ASSIGN_OR_RETURN(std::vector<uint8_t> bytes, ReadFileBytes(path, "image"));
  const std::string ext = LowerExtension(path);
  if (ext == ".tif" || ext == ".tiff") {
    return InvalidArgumentError(
        fmt::format("{}: TIFF images cannot be decoded (stb reads PNG and JPEG); convert it to PNG",
                    path.string()));
  }
  return DecodeImage(bytes.data(), bytes.size(), path.string());
}

namespace {

void AppendToVector(void* context, void* data, int size) {
  auto* out = static_cast<std::vector<uint8_t>*>(context);
  const auto* bytes = static_cast<const uint8_t*>(data);
  out->insert(out->end(), bytes, bytes + size);
}

}  // namespace

Status WriteImage(const Image& image, const fs::path& path, int jpeg_quality) {
  const std::string name = path.string();
  if (image.width <= 0 || image.height <= 0 || image.channels < 1 || image.channels > 4 ||
      image.pixels.size() != static_cast<size_t>(image.width) * image.height * image.channels) {
    return InvalidArgumentError(
        fmt::format("{}: cannot write a {}x{}x{} image with {} bytes (need a non-empty image with "
                    "width * height * channels bytes, 1 to 4 channels)",
                    name, image.width, image.height, image.channels, image.pixels.size()));
  }
  const std::string ext = LowerExtension(path);
  const bool png = ext == ".png";
  const bool jpeg = ext == ".jpg" || ext == ".jpeg";
  if (!png && !jpeg) {
    return InvalidArgumentError(
        fmt::format("{}: unknown image extension '{}'; use .png, .jpg or .jpeg", name, ext));
  }
  if (jpeg && (jpeg_quality < 1 || jpeg_quality > 100)) {
    return InvalidArgumentError(
        fmt::format("{}: jpeg_quality = {} is outside [1, 100]", name, jpeg_quality));
  }
  const fs::path parent = path.parent_path();
  if (!parent.empty() && !fs::is_directory(parent)) {
    return NotFoundError(fmt::format("{}: folder {} does not exist", name, parent.string()));
  }
  std::vector<uint8_t> encoded;
  int ok = 0;
  if (png) {
    ok = stbi_write_png_to_func(AppendToVector, &encoded, image.width, image.height, image.channels,
                                image.pixels.data(), image.width * image.channels);
  } else {
    ok = stbi_write_jpg_to_func(AppendToVector, &encoded, image.width, image.height, image.channels,
                                image.pixels.data(), jpeg_quality);
  }
  if (!ok) return InternalError(fmt::format("{}: stb failed to encode the image", name));
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(encoded.data()),
            static_cast<std::streamsize>(encoded.size()));
  out.close();
  if (!out) return FailedPreconditionError(fmt::format("{}: cannot write the file", name));
  return OkStatus();
}

StatusOr<std::pair<int, int>> ReadImageSize(const fs::path& path) {
  RETURN_IF_ERROR(CheckRegularFile(path, "image"));
  const std::string name = path.string();
  // The whole file: the header that stbi_info reads may be anywhere before
  // the first scan (EXIF thumbnails run to hundreds of kilobytes).
  ASSIGN_OR_RETURN(const std::vector<uint8_t> bytes, ReadFileBytes(path, "image"));
  if (bytes.size() > static_cast<size_t>(std::numeric_limits<int>::max())) {
    return InvalidArgumentError(fmt::format("{}: {} bytes is too large", name, bytes.size()));
  }
  RETURN_IF_ERROR(CheckJpegHuffmanTables(bytes.data(), bytes.size(), name, /*header_only=*/true));
  int width = 0, height = 0, channels = 0;
  if (stbi_info_from_memory(bytes.data(), static_cast<int>(bytes.size()), &width, &height,
                            &channels)) {
    return std::make_pair(width, height);
  }
  const std::string stb_reason = stbi_failure_reason();
  // stb cannot parse TIFF (and a few others): Exiv2 knows their sizes.
  try {
    const auto image = Exiv2::ImageFactory::open(name);
    image->readMetadata();
    if (image->pixelWidth() > 0 && image->pixelHeight() > 0) {
      return std::make_pair(image->pixelWidth(), image->pixelHeight());
    }
  } catch (const std::exception&) {
    // Fall through to stb's reason, the more telling one for PNG/JPEG.
  }
  return DataLossError(fmt::format("{}: cannot read the image size: {}", name, stb_reason));
}

StatusOr<std::vector<fs::path>> ListImageFiles(const fs::path& dir) {
  std::error_code error;
  const fs::file_status status = fs::status(dir, error);
  if (status.type() == fs::file_type::not_found) {
    return NotFoundError(fmt::format("{}: no such folder", dir.string()));
  }
  if (!fs::is_directory(status)) {
    return InvalidArgumentError(
        fmt::format("{}: is not a folder, expected a folder of images", dir.string()));
  }
  std::vector<fs::path> files;
  for (fs::directory_iterator it(dir, error), end; !error && it != end; it.increment(error)) {
    const std::string ext = LowerExtension(it->path());
    if (ext != ".jpg" && ext != ".jpeg" && ext != ".png" && ext != ".tif" && ext != ".tiff") {
      continue;
    }
    std::error_code file_error;
    if (fs::is_regular_file(it->path(), file_error)) files.push_back(it->path());
  }
  if (error) {
    return FailedPreconditionError(
        fmt::format("{}: cannot list the folder: {}", dir.string(), error.message()));
  }
  std::sort(files.begin(), files.end(), [](const fs::path& a, const fs::path& b) {
    return a.filename().string() < b.filename().string();
  });
  return files;
}

Status WriteImageAtomically(const Image& image, const fs::path& path, int jpeg_quality) {
  return WriteAtomicallyWith(
      path, [&](const fs::path& temporary) { return WriteImage(image, temporary, jpeg_quality); });
}

}  // namespace scanplan
