#pragma once

// One scanplan at a time in a work folder: an exclusive flock(2) on
// FOLDER/.scanplan.lock, held while the object lives. The lock's file
// descriptor is inherited by the programs scanplan starts (COLMAP), so a
// COLMAP that outlives its scanplan (the kernel kills it then, see
// recon/colmap_runner.h, but not in no time) still holds it: the next run is
// refused instead of opening the database that orphan is writing (two
// feature extractors on one database end in "SQLite error ... constraint
// failed").

#include <sys/types.h>

#include <filesystem>
#include <string_view>

#include "scanplan/util/status.h"

namespace scanplan {

class FolderLock {
 public:
  // Creates `folder` when missing and locks it. The lock file holds the
  // holder's pid. Errors: FAILED_PRECONDITION naming the folder when it is
  // locked: by a live scanplan (its pid), or by a program a killed scanplan
  // started (the pid in the file is gone: "a COLMAP it started may still
  // run"), with how to find and stop it; or when it cannot be created.
  static StatusOr<FolderLock> Acquire(const std::filesystem::path& folder);

  FolderLock(FolderLock&& other) noexcept;
  FolderLock& operator=(FolderLock&& other) noexcept;
  FolderLock(const FolderLock&) = delete;
  FolderLock& operator=(const FolderLock&) = delete;
  ~FolderLock();

  static constexpr std::string_view kFileName = ".scanplan.lock";

 private:
  explicit FolderLock(int fd) : fd_(fd) {}
  int fd_ = -1;
};

}  // namespace scanplan
