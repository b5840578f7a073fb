#include "scanplan/util/file_util.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fstream>
#include <sstream>
#include <string>

namespace scanplan {
namespace {

namespace fs = std::filesystem;
using ::testing::ElementsAre;
using ::testing::HasSubstr;
using ::testing::IsEmpty;

class FileUtilTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("scanplan_file_util_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string Slurp(const fs::path& path) {
    std::ifstream in(path, std::ios::binary);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
  }
  std::vector<std::string> Names() {
    std::vector<std::string> names;
    for (const auto& e : fs::directory_iterator(dir_))
      names.push_back(e.path().filename().string());
    std::sort(names.begin(), names.end());
    return names;
  }
  fs::path dir_;
};

// A FIFO blocked readers forever and /dev/zero never ended: refused by name.
TEST_F(FileUtilTest, OnlyRegularFilesAreRead) {
  ASSERT_EQ(::mkfifo((dir_ / "pipe").c_str(), 0600), 0);
  for (const fs::path& special : {dir_ / "pipe", fs::path("/dev/zero")}) {
    const Status status = ReadTextFile(special, "mesh").status();
    EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
    EXPECT_THAT(status.message(),
                HasSubstr(special.string() + ": is not a regular file, expected a mesh file"));
  }
  EXPECT_EQ(ReadTextFile(dir_ / "none", "mesh").status().code(), StatusCode::kNotFound);
  EXPECT_THAT(ReadTextFile(dir_, "mesh").status().message(), HasSubstr("is a folder"));
}

TEST_F(FileUtilTest, AtomicWriteReplacesAndRemovesOnlyDeadWritersTemporaries) {
  ASSERT_TRUE(WriteFileAtomically(dir_ / "a.json", "old").ok());
  // A temporary of a killed writer (its pid gone: a child that has exited),
  // one of a live process (this test's parent shell stands in: pid 1), and
  // one of another file: only the first is removed.
  const pid_t child = ::fork();
  if (child == 0) ::_exit(0);
  ASSERT_GT(child, 0);
  ASSERT_EQ(::waitpid(child, nullptr, 0), child);
  const std::string dead = "a.tmp-" + std::to_string(child) + ".json";
  std::ofstream(dir_ / dead) << "{\"half";
  std::ofstream(dir_ / "a.tmp-1.json") << "live";
  std::ofstream(dir_ / "b.tmp-999999.json") << "other";
  ASSERT_TRUE(WriteFileAtomically(dir_ / "a.json", "new").ok());
  EXPECT_EQ(Slurp(dir_ / "a.json"), "new");
  EXPECT_THAT(Names(), ElementsAre("a.json", "a.tmp-1.json", "b.tmp-999999.json"));
  // A failing writer leaves the old file and no temporary.
  const Status failed = WriteAtomicallyWith(dir_ / "a.json", [](const fs::path& temporary) {
    std::ofstream(temporary) << "partial";
    return DataLossError("no");
  });
  EXPECT_EQ(failed.code(), StatusCode::kDataLoss);
  EXPECT_EQ(Slurp(dir_ / "a.json"), "new");
  EXPECT_THAT(Names(), ElementsAre("a.json", "a.tmp-1.json", "b.tmp-999999.json"));
}

// A 4-flight export over a 7-flight one left flights 5-7 in place.
TEST_F(FileUtilTest, AFileSetReplacesTheWholeEarlierSet) {
  const auto is_flight = [](std::string_view name) { return name.starts_with("m-"); };
  std::vector<NamedFile> seven;
  for (int f = 1; f <= 7; ++f) seven.push_back({"m-0" + std::to_string(f) + ".plan", "seven"});
  StatusOr<std::vector<std::string>> removed = ReplaceFileSet(dir_, seven, is_flight);
  ASSERT_TRUE(removed.ok()) << removed.status().ToString();
  EXPECT_THAT(*removed, IsEmpty());
  std::ofstream(dir_ / "notes.txt") << "mine";
  std::vector<NamedFile> four(seven.begin(), seven.begin() + 4);
  for (NamedFile& file : four) file.bytes = "four";
  removed = ReplaceFileSet(dir_, four, is_flight);
  ASSERT_TRUE(removed.ok());
  EXPECT_THAT(*removed, ElementsAre("m-05.plan", "m-06.plan", "m-07.plan"));
  EXPECT_THAT(Names(),
              ElementsAre("m-01.plan", "m-02.plan", "m-03.plan", "m-04.plan", "notes.txt"));
  EXPECT_EQ(Slurp(dir_ / "m-04.plan"), "four");
  // A set that cannot be written touches nothing: its second file's
  // temporary would be a folder.
  fs::create_directories(dir_ / ("m-02.tmp-" + std::to_string(::getpid()) + ".plan"));
  std::vector<NamedFile> two = {{"m-01.plan", "two"}, {"m-02.plan", "two"}};
  EXPECT_FALSE(ReplaceFileSet(dir_, two, is_flight).ok());
  EXPECT_EQ(Slurp(dir_ / "m-01.plan"), "four");
  EXPECT_TRUE(fs::exists(dir_ / "m-04.plan"));
  EXPECT_FALSE(fs::exists(dir_ / ("m-01.tmp-" + std::to_string(::getpid()) + ".plan")));
  fs::remove(dir_ / ("m-02.tmp-" + std::to_string(::getpid()) + ".plan"));
  const Status twice = ReplaceFileSet(dir_, {{"x.plan", "a"}, {"x.plan", "b"}}, is_flight).status();
  EXPECT_THAT(twice.message(), HasSubstr("two files of the set are named 'x.plan'"));
  EXPECT_EQ(ReplaceFileSet(dir_, {{"a/b", "a"}}, is_flight).status().code(),
            StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace scanplan
