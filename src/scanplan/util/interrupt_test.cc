#include "scanplan/util/interrupt.h"

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>

#include "scanplan/util/process_testing.h"

namespace scanplan {
namespace {

namespace fs = std::filesystem;

// Ctrl-C on a scanplan running COLMAP left COLMAP running (its own process
// group) and the temporary file in place. With the handlers, SIGINT and
// SIGTERM kill the registered groups, remove the temporaries, and the process
// dies of the signal.
TEST(InterruptTest, SignalsEndChildGroupsAndRemoveTemporaries) {
  for (const int signal_number : {SIGINT, SIGTERM}) {
    SCOPED_TRACE(signal_number);
    const fs::path temporary = fs::temp_directory_path() /
                               ("scanplan_interrupt_" + std::to_string(::getpid()) + ".tmp-1.json");
    int pipe_fds[2];
    ASSERT_EQ(::pipe(pipe_fds), 0);
    const pid_t run = ::fork();
    if (run == 0) {
      InstallInterruptHandlers();
      const pid_t child = ::fork();
      if (child == 0) {
        ::setpgid(0, 0);
        ::execl("/bin/sleep", "sleep", "30", static_cast<char*>(nullptr));
        ::_exit(3);
      }
      ::setpgid(child, child);  // as posix_spawn's SETPGROUP does, before anyone signals
      const ScopedChildGroup group(child);
      std::ofstream(temporary) << "{\"half";
      const ScopedTemporaryFile registered(temporary);
      (void)!::write(pipe_fds[1], &child, sizeof(child));
      ::pause();
      ::_exit(4);
    }
    pid_t child = 0;
    ASSERT_EQ(::read(pipe_fds[0], &child, sizeof(child)), static_cast<ssize_t>(sizeof(child)));
    ::close(pipe_fds[0]);
    ::close(pipe_fds[1]);
    ASSERT_TRUE(fs::exists(temporary));
    ASSERT_EQ(::kill(run, signal_number), 0);
    int status = 0;
    ASSERT_EQ(::waitpid(run, &status, 0), run);
    EXPECT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == signal_number)
        << "the run should die of the signal, status " << status;
    EXPECT_FALSE(fs::exists(temporary));
    bool ended = ProcessEnded(child);
    for (int i = 0; i < 300 && !ended; ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
      ended = ProcessEnded(child);
    }
    EXPECT_TRUE(ended) << "the child group outlived the interrupted run";
    ::kill(child, SIGKILL);
  }
}

}  // namespace
}  // namespace scanplan
