// `scanplan scan` through the command line: flags reach the loop's options
// (scan.json records them), bad options are named with the right exit
// code before anything is written, a finished folder resumes with nothing
// to do, and one started with other options is refused.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "cli_runner.h"
#include "scanplan/pipeline/scan_options.h"

namespace scanplan {
namespace {

namespace fs = std::filesystem;
using ::scanplan::testing::CliResult;
using ::scanplan::testing::RunCli;
using ::testing::HasSubstr;

class CliScanTest : public ::scanplan::testing::CliTest {};

TEST_F(CliScanTest, BadOptionsAreNamedBeforeAnythingIsWritten) {
  const std::string out = " --out " + (dir_ / "work").string();
  const CliResult kind = RunCli("scan --kind cathedral" + out);
  EXPECT_EQ(kind.exit_code, 1);
  EXPECT_THAT(kind.err, HasSubstr("cathedral"));
  const CliResult method = RunCli("scan --kind block --method fast" + out);
  EXPECT_EQ(method.exit_code, 2);  // a usage error (CLI11)
  EXPECT_THAT(method.err, HasSubstr("--method"));
  const CliResult gsd = RunCli("scan --kind block --gsd 0.001" + out);
  EXPECT_EQ(gsd.exit_code, 1);
  EXPECT_THAT(gsd.err, HasSubstr("--gsd 0.001"));
  const CliResult coverage = RunCli("scan --kind block --target-coverage 1.5" + out);
  EXPECT_EQ(coverage.exit_code, 1);
  EXPECT_THAT(coverage.err, HasSubstr("--target-coverage = 1.5 must be in (0, 1]"));
  const CliResult threads = RunCli("scan --kind block --colmap-threads 0" + out);
  EXPECT_EQ(threads.exit_code, 1);
  EXPECT_THAT(threads.err, HasSubstr("--colmap-threads = 0 must be -1 (all cores) or >= 1"));
  const CliResult scene = RunCli("scan --scene " + (dir_ / "none.obj").string() + out);
  EXPECT_EQ(scene.exit_code, 1);
  EXPECT_THAT(scene.err, HasSubstr("none.obj"));
  // The bundled scene is written for a good start only (it was written
  // before the loop's options were checked): no folder at all.
  EXPECT_FALSE(fs::exists(dir_ / "work"));
}

TEST_F(CliScanTest, FlagsReachTheLoopAndAFinishedFolderResumes) {
  // The survey alone (a nadir pass at 60 m: few photos, one COLMAP run).
  const std::string work = (dir_ / "work").string();
  auto command = [&work](const std::string& gsd) {
    return "scan --kind block --survey nadir --altitude 60 --max-iterations 0 --no-baseline "
           "--gsd " +
           gsd +
           " --clearance 2.5 --point-margin 0.4 --targets deficient --min-gain 0.01 "
           "--max-features 1024 --colmap-matcher --free-space-erosion 3 --seed 7 --out " +
           work;
  };
  const std::string flags = command("0.03");
  const CliResult run = RunCli(flags);
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_THAT(run.out, HasSubstr("0 iterations after the survey"));
  EXPECT_THAT(run.out, HasSubstr("stopped: max iterations"));
  const StatusOr<ScanOptions> read = ReadScanOptions(work);
  ASSERT_TRUE(read.ok()) << read.status().ToString();
  EXPECT_EQ(*read->survey.altitude_m, 60.0);
  EXPECT_FALSE(read->survey.oblique);
  EXPECT_EQ(read->target_gsd_m_per_px, 0.03);
  EXPECT_EQ(read->clearance_m, 2.5);
  EXPECT_EQ(read->point_margin_m, 0.4);
  EXPECT_FALSE(read->uncovered_targets);
  EXPECT_EQ(read->min_view_gain, 0.01);
  EXPECT_EQ(read->recon.max_num_features, 1024);
  EXPECT_FALSE(read->recon.guided_matching);
  EXPECT_EQ(read->free_space.erosion_cells, 3);
  EXPECT_EQ(read->seed, 7u);
  EXPECT_FALSE(read->baseline_qgc);
  EXPECT_EQ(read->method, ScanMethod::kDefault);
  EXPECT_EQ(read->camera.width, 640);  // the sim640 preset
  EXPECT_TRUE(fs::exists(dir_ / "work" / "iter_00" / "report.json"));
  EXPECT_TRUE(fs::exists(dir_ / "work" / "report.md"));

  // The same command again: every step resumed.
  const CliResult again = RunCli(flags);
  ASSERT_EQ(again.exit_code, 0) << again.err;
  // The table of steps (between its header and the figures'): each line
  // marked "(r)", done by the earlier run.
  const size_t begin = again.out.find("iteration  step");
  const size_t end = again.out.find("iteration  photos");
  ASSERT_NE(begin, std::string::npos);
  ASSERT_NE(end, std::string::npos);
  const std::string table = again.out.substr(begin, end - begin);
  int steps = 0;
  for (size_t at = table.find('\n'); at != std::string::npos && at + 1 < table.size();
       at = table.find('\n', at + 1)) {
    const std::string line = table.substr(at + 1, table.find('\n', at + 1) - at - 1);
    if (line.empty()) continue;
    ++steps;
    EXPECT_THAT(line, HasSubstr("(r)"));
  }
  EXPECT_EQ(steps, 4);  // survey, fly, eval, recon
  // Another GSD: refused, naming scan.json and the field (exit 1).
  const CliResult other = RunCli(command("0.04"));
  EXPECT_EQ(other.exit_code, 1);
  EXPECT_THAT(other.err, HasSubstr("scan.json: this work folder was started with "
                                   "target_gsd_m_per_px = 0.03, not 0.04"));
}

}  // namespace
}  // namespace scanplan
