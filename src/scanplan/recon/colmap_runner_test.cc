#include "scanplan/recon/colmap_runner.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <thread>

#include "scanplan/util/process_testing.h"

namespace scanplan {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

class ColmapRunnerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("scanplan_colmap_runner_" +
            std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  // A stand-in for colmap: a shell script with `body`.
  fs::path FakeColmap(const std::string& body) {
    const fs::path path = dir_ / "fake_colmap";
    std::ofstream(path) << "#!/bin/sh\n" << body << "\n";
    fs::permissions(path, fs::perms::owner_all);
    return path;
  }
  ColmapRunnerOptions Options(const fs::path& executable) const {
    return {.executable = executable.string(), .log_dir = dir_ / "logs"};
  }

  fs::path dir_;
};

TEST_F(ColmapRunnerTest, DefaultsAreValidOnceALogFolderIsNamed) {
  EXPECT_TRUE(ColmapRunnerOptions{.log_dir = "logs"}.Check().ok());
  const Status status = ColmapRunnerOptions{}.Check();
  EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(status.message(), HasSubstr("log_dir"));
}

TEST_F(ColmapRunnerTest, BadOptionsNameTheField) {
  const Status limit = ColmapRunnerOptions{.time_limit_s = 0, .log_dir = "l"}.Check();
  EXPECT_THAT(limit.message(), HasSubstr("ColmapRunnerOptions::time_limit_s = 0"));
  const Status threads = ColmapRunnerOptions{.num_threads = 0, .log_dir = "l"}.Check();
  EXPECT_THAT(threads.message(), HasSubstr("ColmapRunnerOptions::num_threads = 0"));
}

TEST_F(ColmapRunnerTest, MissingExecutableSaysHowToInstall) {
  const auto runner = ColmapRunner::Create(Options("no_such_colmap_program"));
  ASSERT_FALSE(runner.ok());
  EXPECT_EQ(runner.status().code(), StatusCode::kUnavailable);
  EXPECT_THAT(runner.status().message(), HasSubstr("no_such_colmap_program"));
  EXPECT_THAT(runner.status().message(), HasSubstr("install_deps.sh"));
}

TEST_F(ColmapRunnerTest, RunsWithArgumentsHeadlessAndLogsOutput) {
  auto runner =
      ColmapRunner::Create(Options(FakeColmap("echo \"cmd=$1 args=$2 $3 qt=$QT_QPA_PLATFORM\"")));
  ASSERT_TRUE(runner.ok()) << runner.status().message();
  const auto run = runner->Run("feature_extractor", {{"--database_path", "db.db"}});
  ASSERT_TRUE(run.ok()) << run.status().message();
  EXPECT_EQ(run->command, "feature_extractor");
  EXPECT_EQ(run->log_path.filename(), "01_feature_extractor.log");
  const std::string tail = TailOfFile(run->log_path);
  EXPECT_THAT(tail, HasSubstr("cmd=feature_extractor args=--database_path db.db qt=offscreen"));
  EXPECT_THAT(tail, HasSubstr("$ "));  // the command line comes first
  EXPECT_EQ(runner->runs().size(), 1u);
}

TEST_F(ColmapRunnerTest, FailureNamesTheLogAndQuotesItsEnd) {
  auto runner =
      ColmapRunner::Create(Options(FakeColmap("echo 'Check failed: bad thing' >&2; exit 3")));
  ASSERT_TRUE(runner.ok());
  const auto run = runner->Run("mapper", {});
  ASSERT_FALSE(run.ok());
  EXPECT_EQ(run.status().code(), StatusCode::kUnavailable);
  EXPECT_THAT(run.status().message(), HasSubstr("colmap mapper failed with exit code 3"));
  EXPECT_THAT(run.status().message(), HasSubstr("01_mapper.log"));
  EXPECT_THAT(run.status().message(), HasSubstr("Check failed: bad thing"));
}

TEST_F(ColmapRunnerTest, TimeLimitKillsTheProcessGroup) {
  ColmapRunnerOptions options = Options(FakeColmap("sleep 30 & sleep 30"));
  options.time_limit_s = 0.3;
  auto runner = ColmapRunner::Create(options);
  ASSERT_TRUE(runner.ok());
  const auto run = runner->Run("exhaustive_matcher", {});
  ASSERT_FALSE(run.ok());
  EXPECT_EQ(run.status().code(), StatusCode::kUnavailable);
  EXPECT_THAT(run.status().message(), HasSubstr("time limit"));
}

TEST_F(ColmapRunnerTest, CancelStopsTheChild) {
  auto runner = ColmapRunner::Create(Options(FakeColmap("sleep 30")));
  ASSERT_TRUE(runner.ok());
  int calls = 0;
  const auto run = runner->Run("mapper", {}, [&](const Progress& p) {
    EXPECT_EQ(p.stage, "mapper");
    return ++calls < 2;
  });
  ASSERT_FALSE(run.ok());
  EXPECT_EQ(run.status().code(), StatusCode::kCancelled);
  EXPECT_EQ(calls, 2);
}

// An executable file that is no program: execve fails in the child, and the
// error comes back as a failure to start, not as a run that exits 127.
TEST_F(ColmapRunnerTest, AnExecutableThatCannotRunIsNamedAsNotStarting) {
  const fs::path path = dir_ / "not_a_program";
  std::ofstream(path) << std::string(1, '\x7f') + "ELF garbage";
  fs::permissions(path, fs::perms::owner_all);
  auto runner = ColmapRunner::Create(Options(path));
  ASSERT_TRUE(runner.ok()) << runner.status().message();
  const auto run = runner->Run("mapper", {});
  ASSERT_FALSE(run.ok());
  EXPECT_EQ(run.status().code(), StatusCode::kUnavailable);
  EXPECT_THAT(run.status().message(),
              HasSubstr("colmap mapper could not start: Exec format error"));
  EXPECT_TRUE(runner->runs().empty());
}

// A SIGKILLed scanplan (no handler can run) left COLMAP writing the
// database for minutes, in its own process group. The child now gets
// SIGKILL when its parent dies.
TEST_F(ColmapRunnerTest, TheChildDiesWithAKilledParent) {
  const fs::path pid_file = dir_ / "colmap.pid";
  const fs::path fake =
      FakeColmap("echo $$ > " + pid_file.string() + ".part && mv " + pid_file.string() + ".part " +
                 pid_file.string() + " && exec sleep 30");
  const pid_t scanplan = ::fork();
  if (scanplan == 0) {
    auto runner = ColmapRunner::Create(Options(fake));
    if (runner.ok()) (void)runner->Run("feature_extractor", {});
    ::_exit(3);
  }
  ASSERT_GT(scanplan, 0);
  pid_t colmap = 0;
  for (int i = 0; i < 500 && colmap == 0; ++i) {  // up to 10 s for the child to start
    std::ifstream(pid_file) >> colmap;
    if (colmap == 0) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  ::kill(scanplan, SIGKILL);
  int status = 0;
  ::waitpid(scanplan, &status, 0);
  ASSERT_GT(colmap, 0) << "the fake colmap never wrote " << pid_file;
  bool ended = false;
  for (int i = 0; i < 250 && !ended; ++i) {  // up to 5 s; `sleep 30` lasts 30
    ended = ProcessEnded(colmap);
    if (!ended) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  EXPECT_TRUE(ended) << "colmap (pid " << colmap << ") outlived its SIGKILLed parent";
  if (!ended) ::kill(colmap, SIGKILL);
}

TEST_F(ColmapRunnerTest, CameraArgsFollowColmapOrder) {
  const auto camera = Camera::Create(CameraModelId::kPinhole, 640, 480, {500, 501.5, 320, 240});
  ASSERT_TRUE(camera.ok());
  const auto [model, params] = ColmapCameraArgs(*camera);
  EXPECT_EQ(model, "PINHOLE");
  EXPECT_EQ(params, "500,501.5,320,240");
}

TEST_F(ColmapRunnerTest, RealColmapRunsWhenInstalled) {
  auto runner = ColmapRunner::Create({.log_dir = dir_ / "logs"});
  if (!runner.ok()) GTEST_FAIL() << runner.status().message();
  const auto run = runner->Run("help", {});
  ASSERT_TRUE(run.ok()) << run.status().message();
  EXPECT_THAT(TailOfFile(run->log_path, 200), HasSubstr("feature_extractor"));
}

}  // namespace
}  // namespace scanplan
