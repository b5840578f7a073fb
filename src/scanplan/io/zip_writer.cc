#include "scanplan/io/zip_writer.h"

#include <fmt/format.h>
#include <minizip/zip.h>
#include <unistd.h>
#include <zlib.h>

#include <atomic>
#include <filesystem>
#include <set>

#include "scanplan/io/file_util.h"

namespace scanplan {
namespace {

namespace fs = std::filesystem;

Status CheckName(const std::string& name, std::set<std::string>& seen) {
  if (name.empty() || name.front() == '/' || name.back() == '/') {
    return InvalidArgumentError(fmt::format("zip entry name \"{}\" is empty or not a file", name));
  }
  for (const fs::path& part : fs::path(name)) {
    if (part == "..") {
      return InvalidArgumentError(fmt::format("zip entry name \"{}\" has a \"..\" part", name));
    }
  }
  if (!seen.insert(name).second) {
    return InvalidArgumentError(fmt::format("zip entry name \"{}\" appears twice", name));
  }
  return OkStatus();
}

}  // namespace

StatusOr<std::string> ZipArchive(const std::vector<ZipEntry>& entries) {
  std::set<std::string> seen;
  for (const ZipEntry& entry : entries) RETURN_IF_ERROR(CheckName(entry.name, seen));

  // minizip (Debian's 1.1) writes only to files: build the archive in a
  // private temporary file and read it back.
  static std::atomic<int> counter{0};
  const fs::path temporary =
      fs::temp_directory_path() /
      fmt::format("scanplan_zip_{}_{}.zip", ::getpid(), counter.fetch_add(1));
  zipFile zip = zipOpen64(temporary.c_str(), APPEND_STATUS_CREATE);
  if (zip == nullptr) {
    return InternalError(fmt::format("cannot create the zip file {}", temporary.string()));
  }
  Status status;
  for (const ZipEntry& entry : entries) {
    zip_fileinfo info{};
    info.tmz_date.tm_year = 1980;  // minizip takes the full year
    info.tmz_date.tm_mday = 1;     // tm_mon 0 = January
    int code = zipOpenNewFileInZip64(zip, entry.name.c_str(), &info, nullptr, 0, nullptr, 0,
                                     nullptr, Z_DEFLATED, Z_BEST_COMPRESSION,
                                     /*zip64=*/entry.bytes.size() >= 0xffffffffu ? 1 : 0);
    if (code == ZIP_OK && !entry.bytes.empty()) {
      code =
          zipWriteInFileInZip(zip, entry.bytes.data(), static_cast<unsigned>(entry.bytes.size()));
    }
    if (code == ZIP_OK) code = zipCloseFileInZip(zip);
    if (code != ZIP_OK) {
      status = InternalError(fmt::format("minizip failed (code {}) writing {}", code, entry.name));
      break;
    }
  }
  if (zipClose(zip, nullptr) != ZIP_OK && status.ok()) {
    status = InternalError("minizip failed closing the archive");
  }
  StatusOr<std::string> bytes =
      status.ok() ? ReadTextFile(temporary, "zip") : StatusOr<std::string>(status);
  std::error_code ignored;
  fs::remove(temporary, ignored);
  return bytes;
}

}  // namespace scanplan
