#include "scanplan/io/zip_archive.h"

#include <fmt/format.h>
#include <minizip/unzip.h>
#include <minizip/zip.h>
#include <unistd.h>
#include <zlib.h>

#include <atomic>
#include <filesystem>
#include <set>

#include "scanplan/util/file_util.h"

namespace scanplan {
namespace {

namespace fs = std::filesystem;

// minizip (Debian's 1.1) reads and writes only files: a private temporary
// file per call.
fs::path TemporaryZip() {
  static std::atomic<int> counter{0};
  return fs::temp_directory_path() /
         fmt::format("scanplan_zip_{}_{}.zip", ::getpid(), counter.fetch_add(1));
}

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

  const fs::path temporary = TemporaryZip();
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

StatusOr<std::vector<ZipEntry>> UnzipArchive(const std::string& archive, std::string_view source) {
  const fs::path temporary = TemporaryZip();
  RETURN_IF_ERROR(WriteFileAtomically(temporary, archive));
  std::vector<ZipEntry> entries;
  Status status;
  unzFile zip = unzOpen64(temporary.c_str());
  if (zip == nullptr) {
    status = DataLossError(fmt::format("{}: not a ZIP archive", source));
  } else {
    for (int code = unzGoToFirstFile(zip); status.ok() && code != UNZ_END_OF_LIST_OF_FILE;
         code = unzGoToNextFile(zip)) {
      char name[1024];
      unz_file_info64 info;
      if (code != UNZ_OK ||
          unzGetCurrentFileInfo64(zip, &info, name, sizeof(name), nullptr, 0, nullptr, 0) !=
              UNZ_OK ||
          unzOpenCurrentFile(zip) != UNZ_OK) {
        status = DataLossError(fmt::format("{}: a broken ZIP entry", source));
        break;
      }
      ZipEntry entry{.name = name, .bytes = std::string(info.uncompressed_size, '\0')};
      const int read = entry.bytes.empty()
                           ? 0
                           : unzReadCurrentFile(zip, entry.bytes.data(),
                                                static_cast<unsigned>(entry.bytes.size()));
      // Closing checks the CRC of what was read.
      if (unzCloseCurrentFile(zip) != UNZ_OK || read != static_cast<int>(entry.bytes.size())) {
        status = DataLossError(fmt::format("{}: ZIP entry {} is damaged", source, entry.name));
        break;
      }
      entries.push_back(std::move(entry));
    }
    unzClose(zip);
  }
  std::error_code ignored;
  fs::remove(temporary, ignored);
  if (!status.ok()) return status;
  return entries;
}

}  // namespace scanplan
