#pragma once

// Ending scanplan cleanly on SIGINT (Ctrl-C) and SIGTERM: the process groups
// of the child programs it started (COLMAP) are killed, its temporary files
// are removed, then it dies of the same signal (exit status 128 + N, as a
// shell and a resume expect). Without this a COLMAP child, in its own
// process group, outlives scanplan and goes on writing the database the
// next run opens.
//
// The registries are fixed tables of kMaxRegistered slots read by the
// signal handler (async-signal-safe: kill and unlink only). Thread-safe.

#include <sys/types.h>

#include <filesystem>

namespace scanplan {

inline constexpr int kMaxRegistered = 64;

// Installs the handlers for SIGINT and SIGTERM (once; later calls do
// nothing). The CLI calls it first thing.
void InstallInterruptHandlers();

// A child process group killed (SIGKILL) if scanplan is interrupted while it
// runs; registered for the lifetime of the object. When every slot is taken
// the group is not registered (a warning is logged).
class ScopedChildGroup {
 public:
  explicit ScopedChildGroup(pid_t process_group);
  ~ScopedChildGroup();
  ScopedChildGroup(const ScopedChildGroup&) = delete;
  ScopedChildGroup& operator=(const ScopedChildGroup&) = delete;

 private:
  int slot_;
};

// A temporary file removed if scanplan is interrupted while it exists;
// registered for the lifetime of the object. Paths longer than 4095 bytes,
// or beyond the table, are not registered.
class ScopedTemporaryFile {
 public:
  explicit ScopedTemporaryFile(const std::filesystem::path& path);
  ~ScopedTemporaryFile();
  ScopedTemporaryFile(const ScopedTemporaryFile&) = delete;
  ScopedTemporaryFile& operator=(const ScopedTemporaryFile&) = delete;

 private:
  int slot_;
};

}  // namespace scanplan
