#include "scanplan/util/folder_lock.h"

#include <fcntl.h>
#include <fmt/format.h>
#include <signal.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <string>
#include <utility>

namespace scanplan {

StatusOr<FolderLock> FolderLock::Acquire(const std::filesystem::path& folder) {
  std::error_code error;
  std::filesystem::create_directories(folder, error);
  if (error) {
    return FailedPreconditionError(
        fmt::format("{}: cannot create the folder: {}", folder.string(), error.message()));
  }
  const std::filesystem::path path = folder / kFileName;
  // No O_CLOEXEC: children inherit the descriptor, and with it the lock.
  const int fd = open(path.c_str(), O_RDWR | O_CREAT, 0644);
  if (fd < 0) {
    return FailedPreconditionError(
        fmt::format("{}: cannot open the lock file: {}", path.string(), std::strerror(errno)));
  }
  if (flock(fd, LOCK_EX | LOCK_NB) != 0) {
    const int lock_errno = errno;
    char text[32] = {};
    const ssize_t n = pread(fd, text, sizeof(text) - 1, 0);
    close(fd);
    if (lock_errno != EWOULDBLOCK) {
      return FailedPreconditionError(
          fmt::format("{}: cannot lock: {}", path.string(), std::strerror(lock_errno)));
    }
    const long holder = n > 0 ? std::strtol(text, nullptr, 10) : 0;
    const bool alive = holder > 0 && (kill(static_cast<pid_t>(holder), 0) == 0 || errno == EPERM);
    if (alive) {
      return FailedPreconditionError(fmt::format(
          "{}: another scanplan (pid {}) is working in this folder; wait for it or stop it "
          "(kill {})",
          folder.string(), holder, holder));
    }
    return FailedPreconditionError(fmt::format(
        "{}: a program started by a scanplan that was killed (pid {}) still works in this "
        "folder, most likely COLMAP writing its database; stop it first (fuser -v {} shows "
        "it), then run again",
        folder.string(), holder, path.string()));
  }
  const std::string pid = std::to_string(getpid()) + "\n";
  if (ftruncate(fd, 0) != 0 || pwrite(fd, pid.data(), pid.size(), 0) < 0) {
    close(fd);
    return FailedPreconditionError(
        fmt::format("{}: cannot write the lock file: {}", path.string(), std::strerror(errno)));
  }
  return FolderLock(fd);
}

FolderLock::FolderLock(FolderLock&& other) noexcept : fd_(std::exchange(other.fd_, -1)) {}

FolderLock& FolderLock::operator=(FolderLock&& other) noexcept {
  if (this != &other) {
    if (fd_ >= 0) close(fd_);
    fd_ = std::exchange(other.fd_, -1);
  }
  return *this;
}

FolderLock::~FolderLock() {
  if (fd_ >= 0) close(fd_);
}

}  // namespace scanplan
