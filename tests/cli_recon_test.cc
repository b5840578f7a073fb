// `scanplan recon`'s argument errors (the runs are in recon_*_test.cc).

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "cli_runner.h"

namespace scanplan {
namespace {

using ::scanplan::testing::CliResult;
using ::scanplan::testing::RunCli;
using ::testing::HasSubstr;

class CliReconTest : public ::scanplan::testing::CliTest {};

TEST_F(CliReconTest, NeedsExactlyOnePoseSource) {
  const std::string base = "recon --images " + dir_.string() + " --out " + dir_.string() + "/out";
  const CliResult neither = RunCli(base);
  EXPECT_EQ(neither.exit_code, 1);
  EXPECT_THAT(neither.err, HasSubstr("give exactly one of --poses"));
  const CliResult both = RunCli(base + " --gps-exif --poses " + dir_.string());
  EXPECT_EQ(both.exit_code, 1);
  EXPECT_THAT(both.err, HasSubstr("give exactly one of --poses"));
}

TEST_F(CliReconTest, EmptyPhotoFolderExitsOne) {
  const CliResult result =
      RunCli("recon --gps-exif --images " + dir_.string() + " --out " + dir_.string() + "/out");
  EXPECT_EQ(result.exit_code, 1);
  EXPECT_THAT(result.err, HasSubstr("holds no photos"));
  EXPECT_FALSE(std::filesystem::exists(dir_ / "out"));
}

TEST_F(CliReconTest, BadCameraAndMatchingAreNamed) {
  const std::string base =
      "recon --gps-exif --images " + dir_.string() + " --out " + dir_.string() + "/out";
  const CliResult camera = RunCli(base + " --camera NOPE,1,2");
  EXPECT_EQ(camera.exit_code, 1);
  EXPECT_THAT(camera.err, HasSubstr("--camera"));
  const CliResult matching = RunCli(base + " --matching sometimes");
  EXPECT_EQ(matching.exit_code, 2);  // CLI11 rejects it: usage
  EXPECT_THAT(matching.err, HasSubstr("--matching"));
}

TEST_F(CliReconTest, ColmapThreadsAreNamed) {
  // A photo folder with a photo: the options are checked before COLMAP runs.
  std::filesystem::create_directories(dir_ / "photos");
  const std::string base = "recon --gps-exif --images " + dir_.string() + "/photos --out " +
                           dir_.string() + "/out --colmap-threads ";
  for (const char* threads : {"0", "-2"}) {
    const CliResult result = RunCli(base + threads);
    EXPECT_EQ(result.exit_code, 1) << threads;
    EXPECT_THAT(result.err, HasSubstr(std::string("--colmap-threads = ") + threads +
                                      " must be -1 (all cores) or >= 1"));
  }
}

}  // namespace
}  // namespace scanplan
