#pragma once

// Reading and writing 8-bit raster images (texture maps, rendered photos,
// masks) and listing the photos of a folder. Decoding and encoding use stb
// (stb_image / stb_image_write), so the formats are those stb knows: PNG and
// JPEG (baseline and progressive) are the ones scanplan relies on; BMP, TGA,
// GIF (first frame), PSD (composite), HDR and PNM decode too. TIFF does not
// decode (only its size can be read, through Exiv2).
//
// Pixels follow geometry/image.h: row-major, top row first, channels
// interleaved. 16-bit PNGs are reduced to 8 bits. The EXIF orientation tag is
// NOT applied: pixels are returned as stored.
//
// All functions are thread-safe (stb's failure reason is thread-local) and
// never print.

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "scanplan/geometry/image.h"
#include "scanplan/util/file_util.h"
#include "scanplan/util/status.h"

namespace scanplan {

// Decodes the image file at `path` with its channels as stored (1 grey,
// 2 grey+alpha is widened to 4 = RGBA, 3 RGB, 4 RGBA).
// Errors: NOT_FOUND when the file does not exist; INVALID_ARGUMENT when it is
// a folder or a format stb cannot decode (TIFF); DATA_LOSS when the data is
// corrupt or truncated (stb's reason is in the message). Messages name the file.
StatusOr<Image> ReadImage(const std::filesystem::path& path);

// Decodes an image held in memory (e.g. a PNG or JPEG embedded in a GLB).
// `name` is only used in error messages ("model.glb: embedded texture 0").
// Channels as in ReadImage. Errors: DATA_LOSS when the bytes do not decode.
StatusOr<Image> DecodeImage(const uint8_t* data, size_t size, std::string_view name);

// Writes `image` to `path`, format chosen by the extension (case-insensitive):
// .png (lossless, all channel counts) or .jpg/.jpeg (`jpeg_quality` in
// [1, 100]; an alpha channel is dropped). Overwrites an existing file.
// Errors: INVALID_ARGUMENT for an empty or inconsistent image, another
// extension or a quality out of range; NOT_FOUND when the parent folder does
// not exist; FAILED_PRECONDITION when the file cannot be written.
Status WriteImage(const Image& image, const std::filesystem::path& path, int jpeg_quality = 95);
// WriteImage through WriteAtomicallyWith (file_util.h): a reader never sees
// a half-written image; creates missing parent folders.
Status WriteImageAtomically(const Image& image, const std::filesystem::path& path,
                            int jpeg_quality = 95);

// Width and height in pixels, read from the file header without decoding
// pixels (stb_info; TIFF and other formats stb cannot parse through Exiv2).
// Errors as in ReadImage.
StatusOr<std::pair<int, int>> ReadImageSize(const std::filesystem::path& path);

// The image files directly in `dir` (not recursive): regular files (or links
// to them) whose extension is .jpg, .jpeg, .png, .tif or .tiff in any case,
// sorted by file name (byte order). An empty folder gives an empty list.
// Errors: NOT_FOUND when `dir` does not exist, INVALID_ARGUMENT when it is not
// a folder.
StatusOr<std::vector<std::filesystem::path>> ListImageFiles(const std::filesystem::path& dir);

}  // namespace scanplan
