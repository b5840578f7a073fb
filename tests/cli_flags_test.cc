// Every value option of the planning commands, given a value no user means
// (nan, -1, 1e308): the command either runs (exit 0), or refuses with exit 1
// and a message that names the flag and no internal field ("SurveyOptions::
// speed_mps", "raise FlightZoneOptions::resolution_m"), or is a usage error
// (exit 2); never a crash (exit >= 3) and never a silently wrong mission.
// About 40 messages named internals before this test (issue 25).

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <regex>
#include <set>
#include <string>
#include <vector>

#include "cli_runner.h"

namespace scanplan {
namespace {

namespace fs = std::filesystem;
using ::scanplan::testing::CliResult;
using ::scanplan::testing::RunCli;

class CliFlagsTest : public ::scanplan::testing::CliTest {
 protected:
  // The flags of `command` that take a value, from its --help.
  std::vector<std::string> ValueFlags(const std::string& command) {
    const CliResult help = RunCli(command + " --help");
    EXPECT_EQ(help.exit_code, 0) << help.err;
    static const std::regex kFlag(R"(\n +(?:-[a-z],)?(--[a-z0-9-]+) (?:FLOAT|INT|TEXT|UINT))");
    std::set<std::string> flags;
    for (std::sregex_iterator it(help.out.begin(), help.out.end(), kFlag), end; it != end; ++it) {
      flags.insert((*it)[1]);
    }
    return {flags.begin(), flags.end()};
  }

  // Runs `base` with each value flag set to each bad value in turn.
  void Sweep(const std::string& base, const std::set<std::string>& skip) {
    const std::string command = base.substr(0, base.find(" --"));
    const std::vector<std::string> flags = ValueFlags(command);
    ASSERT_GE(flags.size(), 3u) << command;
    static const std::regex kInternal(R"(\b[A-Z][A-Za-z]*::|\b[a-z]+_[a-z_]*(m|s|deg|mps|px)\b)");
    for (const std::string& flag : flags) {
      if (skip.contains(flag)) continue;
      for (const char* value : {"nan", "-1", "1e308"}) {
        SCOPED_TRACE(command + " " + flag + " " + value);
        const CliResult result = RunCli(base + " " + flag + " " + value);
        EXPECT_LE(result.exit_code, 2) << result.err;
        if (result.exit_code != 1) continue;
        EXPECT_THAT(result.err, ::testing::HasSubstr(flag));
        EXPECT_FALSE(std::regex_search(result.err, kInternal)) << result.err;
      }
    }
  }
};

TEST_F(CliFlagsTest, EveryBadValueIsRefusedNamingItsFlag) {
  const fs::path sample = fs::path(SCANPLAN_TEST_DATA_DIR) / "sample";
  const std::string mesh = (sample / "box_textured.obj").string();
  const std::string d = dir_.string();
  ASSERT_EQ(RunCli("survey --roi rect:0,0,30,20 --altitude 20 --camera sim640 --out " + d +
                   "/survey.json")
                .exit_code,
            0);
  ASSERT_EQ(RunCli("views --mesh " + mesh + " --camera sim640 --gsd 0.005 --target all " +
                   "--clearance 0.5 --out " + d + "/views.json")
                .exit_code,
            0);
  ASSERT_EQ(
      RunCli("plan --views " + d + "/views.json --mesh " + mesh +
             " --home 0,-10,0 --roi rect:-20,-20,20,20 --clearance 1 --out " + d + "/plan.json")
          .exit_code,
      0);
  ASSERT_EQ(RunCli("fly --scene " + mesh + " --mission " + d + "/plan.json --out " + d + "/flown")
                .exit_code,
            0);
  const std::set<std::string> outputs = {"--out", "--labels"};  // files they write
  Sweep("survey --roi rect:0,0,30,20 --altitude 20 --camera sim640 --out " + d + "/s.json",
        outputs);
  Sweep("views --mesh " + mesh + " --camera sim640 --gsd 0.005 --target all --clearance 0.5 " +
            "--out " + d + "/v.json",
        outputs);
  Sweep("plan --views " + d + "/views.json --mesh " + mesh +
            " --home 0,-10,0 --roi rect:-20,-20,20,20 --clearance 1 --out " + d + "/p.json",
        outputs);
  Sweep("export --mission " + d + "/survey.json --origin 50,0,10 --format plan --out " + d +
            "/x.plan",
        outputs);
  Sweep("fly --scene " + mesh + " --mission " + d + "/plan.json --out " + d + "/f", outputs);
  Sweep("render --scene " + mesh + " --cameras " + d + "/flown/sparse --out " + d + "/r", outputs);
  Sweep("eval coverage --scene " + mesh + " --cameras " + d + "/flown/sparse --gsd 0.01", outputs);
  Sweep("scene --kind block --out " + d + "/scene/b.obj", outputs);
  Sweep("bench tsp --grid 4x4", outputs);
}

// `next` runs COLMAP on real photos once its options pass, so the sweep
// above cannot run it; each option the library checks, given a bad value,
// is refused before any photo is read, naming the flag (it named
// "NextFlightOptions::target_gsd_m_per_px", and --max-image-size 5 reached
// COLMAP).
TEST_F(CliFlagsTest, NextRefusesBadOptionsNamingTheFlag) {
  const std::string base =
      "next --photos " + (dir_ / "empty").string() + " --out " + (dir_ / "next").string();
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"--gsd -1", "--gsd = -1 must be > 0"},
      {"--clearance nan", "--clearance = nan must be > 0"},
      {"--max-flight-time-s 0", "--max-flight-time-s = 0 must be > 0"},
      {"--free-space-closing 9", "--free-space-closing = 9 must be in [0, 8]"},
      {"--max-image-size 5", "--max-image-size = 5 must be >= 100 px"},
      {"--max-features 99", "--max-features = 99 must be >= 100"},
      {"--colmap-threads 0", "--colmap-threads = 0 must be -1 (all cores) or >= 1"},
      {"--colmap-threads -2", "--colmap-threads = -2 must be -1 (all cores) or >= 1"}};
  static const std::regex kInternal(R"(\b[A-Z][A-Za-z]*::|\b[a-z]+_[a-z_]*\b)");
  for (const auto& [option, message] : cases) {
    SCOPED_TRACE(option);
    const CliResult result = RunCli(base + " " + option);
    EXPECT_EQ(result.exit_code, 1) << result.err;
    EXPECT_THAT(result.err, ::testing::HasSubstr("scanplan next: error: " + message));
    EXPECT_FALSE(std::regex_search(result.err, kInternal)) << result.err;
  }
  EXPECT_FALSE(fs::exists(dir_ / "next"));  // refused before anything was written
}

}  // namespace
}  // namespace scanplan
