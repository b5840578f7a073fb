#include "scanplan/io/zip_archive.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <map>
#include <string>

namespace scanplan {
namespace {

using ::testing::HasSubstr;

std::map<std::string, std::string> Unzip(const std::string& archive) {
  const StatusOr<std::vector<ZipEntry>> entries = UnzipArchive(archive, "test.zip");
  EXPECT_TRUE(entries.ok()) << entries.status().ToString();
  std::map<std::string, std::string> read;
  if (entries.ok()) {
    for (const ZipEntry& entry : *entries) read[entry.name] = entry.bytes;
  }
  return read;
}

TEST(ZipArchiveTest, EntriesReadBackAndBytesAreDeterministic) {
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

TEST(ZipArchiveTest, DamagedArchivesAreDataLoss) {
  const StatusOr<std::string> archive =
      ZipArchive({{.name = "a.txt", .bytes = std::string(5000, 'a')}});
  ASSERT_TRUE(archive.ok());
  EXPECT_EQ(UnzipArchive("not a zip", "x.kmz").status().code(), StatusCode::kDataLoss);
  EXPECT_THAT(UnzipArchive("not a zip", "x.kmz").status().message(), HasSubstr("x.kmz"));
  // A flipped byte inside the deflated data: the CRC check catches it.
  std::string damaged = *archive;
  damaged[60] = static_cast<char>(damaged[60] ^ 0x5a);
  EXPECT_FALSE(UnzipArchive(damaged, "x.kmz").ok());
}

TEST(ZipArchiveTest, BadNamesAreRefused) {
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
