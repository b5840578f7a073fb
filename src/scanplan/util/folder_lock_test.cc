#include "scanplan/util/folder_lock.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <string>
#include <thread>

namespace scanplan {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

fs::path TestDir() {
  const fs::path dir =
      fs::temp_directory_path() / ("scanplan_folder_lock_" + std::to_string(::getpid()) + "_" +
                                   ::testing::UnitTest::GetInstance()->current_test_info()->name());
  fs::remove_all(dir);
  return dir;
}

TEST(FolderLockTest, OneHolderAtATime) {
  const fs::path dir = TestDir();
  {
    StatusOr<FolderLock> first = FolderLock::Acquire(dir);
    ASSERT_TRUE(first.ok()) << first.status().ToString();
    const Status second = FolderLock::Acquire(dir).status();
    EXPECT_EQ(second.code(), StatusCode::kFailedPrecondition);
    EXPECT_THAT(second.message(), HasSubstr("another scanplan (pid " + std::to_string(::getpid())));
  }
  EXPECT_TRUE(FolderLock::Acquire(dir).ok()) << "released when the holder goes";
  fs::remove_all(dir);
}

// What a SIGKILLed scanplan leaves: its COLMAP child, in a process group of
// its own, still running with the inherited lock. The next run is refused
// until that child is gone.
TEST(FolderLockTest, AnOrphanOfAKilledRunKeepsTheFolderLocked) {
  const fs::path dir = TestDir();
  int pipe_fds[2];
  ASSERT_EQ(::pipe(pipe_fds), 0);
  const pid_t run = ::fork();
  if (run == 0) {  // the "scanplan" run: lock, start a child, die without cleaning up
    StatusOr<FolderLock> lock = FolderLock::Acquire(dir);
    if (!lock.ok()) ::_exit(2);
    const pid_t orphan = ::fork();
    if (orphan == 0) {
      ::setpgid(0, 0);
      ::execl("/bin/sleep", "sleep", "30", static_cast<char*>(nullptr));
      ::_exit(3);
    }
    (void)!::write(pipe_fds[1], &orphan, sizeof(orphan));
    ::_exit(0);  // as SIGKILL would: no destructor runs
  }
  pid_t orphan = 0;
  ASSERT_EQ(::read(pipe_fds[0], &orphan, sizeof(orphan)), static_cast<ssize_t>(sizeof(orphan)));
  ::close(pipe_fds[0]);
  ::close(pipe_fds[1]);
  int status = 0;
  ASSERT_EQ(::waitpid(run, &status, 0), run);
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);

  const Status refused = FolderLock::Acquire(dir).status();
  EXPECT_EQ(refused.code(), StatusCode::kFailedPrecondition);
  EXPECT_THAT(refused.message(), HasSubstr("a program started by a scanplan that was killed (pid " +
                                           std::to_string(run) + ") still works in this folder"));
  ::kill(orphan, SIGKILL);
  // The orphan was re-parented: wait until its descriptor (and lock) is gone.
  StatusOr<FolderLock> after = FolderLock::Acquire(dir);
  for (int i = 0; i < 500 && !after.ok(); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
    after = FolderLock::Acquire(dir);
  }
  EXPECT_TRUE(after.ok()) << after.status().ToString();
  fs::remove_all(dir);
}

}  // namespace
}  // namespace scanplan
