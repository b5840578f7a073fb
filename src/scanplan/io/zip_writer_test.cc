#include "scanplan/io/zip_writer.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <minizip/unzip.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <string>

namespace scanplan {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

// Reads every entry of a ZIP archive held in memory with minizip's reader.
std::map<std::string, std::string> Unzip(const std::string& archive) {
  const fs::path path =
      fs::temp_directory_path() / ("scanplan_zip_test_" + std::to_string(::getpid()) + ".zip");
  std::ofstream(path, std::ios::binary) << archive;
  std::map<std::string, std::string> entries;
  unzFile zip = unzOpen64(path.c_str());
  EXPECT_NE(zip, nullptr);
  if (zip == nullptr) return entries;
  for (int code = unzGoToFirstFile(zip); code == UNZ_OK; code = unzGoToNextFile(zip)) {
    char name[512];
    unz_file_info64 info;
    EXPECT_EQ(unzGetCurrentFileInfo64(zip, &info, name, sizeof(name), nullptr, 0, nullptr, 0),
              UNZ_OK);
    EXPECT_EQ(info.compression_method, 8u) << name;  // deflate
    EXPECT_EQ(unzOpenCurrentFile(zip), UNZ_OK);
    std::string bytes(info.uncompressed_size, '\0');
    if (!bytes.empty()) {
      EXPECT_EQ(unzReadCurrentFile(zip, bytes.data(), static_cast<unsigned>(bytes.size())),
                static_cast<int>(bytes.size()));
    }
    EXPECT_EQ(unzCloseCurrentFile(zip), UNZ_OK);  // checks the CRC
    entries[name] = bytes;
  }
  unzClose(zip);
  fs::remove(path);
  return entries;
}

TEST(ZipWriterTest, EntriesReadBackAndBytesAreDeterministic) {
  const std::string big(100000, 'x');
  const std::vector<ZipEntry> entries = {
      {.name = "wpmz/template.kml", .bytes = "<kml/>\n"},
      {.name = "wpmz/waylines.wpml", .bytes = big},
      {.name = "empty.txt", .bytes = ""},
  };
  const StatusOr<std::string> archive = ZipArchive(entries);
  ASSERT_TRUE(archive.ok()) << archive.status().ToString();
  EXPECT_EQ(archive->substr(0, 4), std::string("PK\x03\x04", 4));
  EXPECT_LT(archive->size(), 2000u);  // 100 kB of one letter deflates to almost nothing
  const std::map<std::string, std::string> read = Unzip(*archive);
  ASSERT_EQ(read.size(), 3u);
  EXPECT_EQ(read.at("wpmz/template.kml"), "<kml/>\n");
  EXPECT_EQ(read.at("wpmz/waylines.wpml"), big);
  EXPECT_EQ(read.at("empty.txt"), "");
  // No folder entries (as `zip -D`), and the same bytes every time.
  EXPECT_FALSE(read.contains("wpmz/"));
  EXPECT_EQ(*ZipArchive(entries), *archive);
}

TEST(ZipWriterTest, BadNamesAreRefused) {
  for (const char* name : {"", "/abs.txt", "a/../b.txt", "folder/"}) {
    const StatusOr<std::string> archive = ZipArchive({{.name = name, .bytes = "x"}});
    ASSERT_FALSE(archive.ok()) << name;
    EXPECT_EQ(archive.status().code(), StatusCode::kInvalidArgument) << name;
  }
  const StatusOr<std::string> twice =
      ZipArchive({{.name = "a.txt", .bytes = "1"}, {.name = "a.txt", .bytes = "2"}});
  EXPECT_THAT(twice.status().message(), HasSubstr("appears twice"));
}

}  // namespace
}  // namespace scanplan
