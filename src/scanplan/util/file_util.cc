#include "scanplan/util/file_util.h"

#include <fcntl.h>
#include <fmt/format.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <memory>
#include <set>
#include <system_error>

#include "scanplan/util/interrupt.h"

namespace scanplan {

namespace fs = std::filesystem;

std::string LowerExtension(const fs::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

Status CheckRegularFile(const fs::path& path, std::string_view what) {
  std::error_code error;
  const fs::file_status status = fs::status(path, error);
  if (status.type() == fs::file_type::not_found) {
    return NotFoundError(fmt::format("{}: no such file", path.string()));
  }
  if (error) {
    return FailedPreconditionError(
        fmt::format("{}: cannot inspect: {}", path.string(), error.message()));
  }
  if (fs::is_directory(status)) {
    return InvalidArgumentError(
        fmt::format("{}: is a folder, expected a {} file", path.string(), what));
  }
  if (!fs::is_regular_file(status)) {
    return InvalidArgumentError(
        fmt::format("{}: is not a regular file, expected a {} file", path.string(), what));
  }
  return OkStatus();
}

StatusOr<std::vector<uint8_t>> ReadFileBytes(const fs::path& path, std::string_view what) {
  RETURN_IF_ERROR(CheckRegularFile(path, what));
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in)
    return FailedPreconditionError(fmt::format("{}: cannot open for reading", path.string()));
  const std::streamoff size = in.tellg();
  std::vector<uint8_t> bytes(static_cast<size_t>(std::max<std::streamoff>(size, 0)));
  in.seekg(0);
  if (!bytes.empty() && !in.read(reinterpret_cast<char*>(bytes.data()), size)) {
    return FailedPreconditionError(fmt::format("{}: read failed", path.string()));
  }
  return bytes;
}

StatusOr<std::string> ReadTextFile(const fs::path& path, std::string_view what) {
  ASSIGN_OR_RETURN(const std::vector<uint8_t> bytes, ReadFileBytes(path, what));
  return std::string(bytes.begin(), bytes.end());
}

namespace {

fs::path TemporaryFor(const fs::path& path) {
  fs::path temporary = path;
  temporary.replace_filename(path.stem().string() + ".tmp-" + std::to_string(::getpid()) +
                             path.extension().string());
  return temporary;
}

// Removes "<stem>.tmp-<pid><extension>" files beside `path` whose pid is no
// longer running (a killed writer's); best effort.
void RemoveStaleTemporaries(const fs::path& path) {
  const std::string prefix = path.stem().string() + ".tmp-";
  const std::string extension = path.extension().string();
  std::error_code error;
  const fs::path folder = path.has_parent_path() ? path.parent_path() : fs::path(".");
  for (fs::directory_iterator it(folder, error), end; !error && it != end; it.increment(error)) {
    const std::string name = it->path().filename().string();
    if (name.size() <= prefix.size() + extension.size() || !name.starts_with(prefix) ||
        !name.ends_with(extension)) {
      continue;
    }
    const std::string digits =
        name.substr(prefix.size(), name.size() - prefix.size() - extension.size());
    if (digits.empty() || digits.size() > 9 ||
        !std::all_of(digits.begin(), digits.end(), [](char c) { return c >= '0' && c <= '9'; })) {
      continue;
    }
    const pid_t pid = static_cast<pid_t>(std::stol(digits));
    if (pid == ::getpid() || ::kill(pid, 0) == 0 || errno != ESRCH) continue;
    std::error_code ignored;
    fs::remove(it->path(), ignored);
  }
}

Status SyncPath(const fs::path& path, bool folder) {
  const int fd = ::open(path.c_str(), (folder ? O_DIRECTORY : 0) | O_RDONLY | O_CLOEXEC);
  if (fd < 0 || ::fsync(fd) != 0) {
    const std::string reason = std::strerror(errno);
    if (fd >= 0) ::close(fd);
    return FailedPreconditionError(
        fmt::format("{}: cannot flush to disk: {}", path.string(), reason));
  }
  ::close(fd);
  return OkStatus();
}

Status CreateParent(const fs::path& path) {
  if (!path.has_parent_path()) return OkStatus();
  std::error_code error;
  fs::create_directories(path.parent_path(), error);
  if (error) {
    return FailedPreconditionError(fmt::format("{}: cannot create the folder: {}",
                                               path.parent_path().string(), error.message()));
  }
  return OkStatus();
}

fs::path FolderOf(const fs::path& path) {
  return path.has_parent_path() ? path.parent_path() : fs::path(".");
}

Status WriteBytes(const fs::path& temporary, std::string_view content) {
  std::ofstream out(temporary, std::ios::binary | std::ios::trunc);
  out.write(content.data(), static_cast<std::streamsize>(content.size()));
  out.flush();
  if (!out) return FailedPreconditionError(fmt::format("{}: cannot write", temporary.string()));
  return OkStatus();
}

}  // namespace

Status WriteAtomicallyWith(const fs::path& path,
                           const std::function<Status(const fs::path& temporary)>& write) {
  RETURN_IF_ERROR(CreateParent(path));
  RemoveStaleTemporaries(path);
  const fs::path temporary = TemporaryFor(path);
  const ScopedTemporaryFile registered(temporary);
  std::error_code error;
  Status status = write(temporary);
  if (status.ok()) status = SyncPath(temporary, false);
  if (!status.ok()) {
    fs::remove(temporary, error);
    return status;
  }
  fs::rename(temporary, path, error);
  if (error) {
    std::error_code ignored;
    fs::remove(temporary, ignored);
    return FailedPreconditionError(fmt::format("{}: cannot rename {} over it: {}", path.string(),
                                               temporary.string(), error.message()));
  }
  return SyncPath(FolderOf(path), true);
}

Status WriteFileAtomically(const fs::path& path, std::string_view content) {
  return WriteAtomicallyWith(
      path, [&](const fs::path& temporary) { return WriteBytes(temporary, content); });
}

StatusOr<std::vector<std::string>> ReplaceFileSet(
    const fs::path& folder, const std::vector<NamedFile>& files,
    const std::function<bool(std::string_view name)>& belongs_to_set) {
  std::set<std::string> names;
  for (const NamedFile& file : files) {
    if (file.name.empty() || file.name.find('/') != std::string::npos) {
      return InvalidArgumentError(
          fmt::format("{}: '{}' is not a file name inside the folder", folder.string(), file.name));
    }
    if (!names.insert(file.name).second) {
      return InvalidArgumentError(
          fmt::format("{}: two files of the set are named '{}'", folder.string(), file.name));
    }
  }
  std::error_code error;
  fs::create_directories(folder, error);
  if (error) {
    return FailedPreconditionError(
        fmt::format("{}: cannot create the folder: {}", folder.string(), error.message()));
  }
  // 1. Every temporary written and synced, or none left behind.
  std::vector<fs::path> temporaries;
  std::vector<std::unique_ptr<ScopedTemporaryFile>> registered;
  const auto remove_temporaries = [&] {
    std::error_code ignored;
    for (const fs::path& t : temporaries) fs::remove(t, ignored);
  };
  for (const NamedFile& file : files) {
    RemoveStaleTemporaries(folder / file.name);
    temporaries.push_back(TemporaryFor(folder / file.name));
    registered.push_back(std::make_unique<ScopedTemporaryFile>(temporaries.back()));
    Status status = WriteBytes(temporaries.back(), file.bytes);
    if (status.ok()) status = SyncPath(temporaries.back(), false);
    if (!status.ok()) {
      remove_temporaries();
      return status;
    }
  }
  // 2. All renamed into place.
  for (size_t i = 0; i < files.size(); ++i) {
    fs::rename(temporaries[i], folder / files[i].name, error);
    if (error) {
      remove_temporaries();
      return FailedPreconditionError(fmt::format("{}: cannot rename {} over it: {}",
                                                 (folder / files[i].name).string(),
                                                 temporaries[i].string(), error.message()));
    }
  }
  // 3. The earlier set's files that the new one does not have.
  std::vector<std::string> removed;
  for (fs::directory_iterator it(folder, error), end; !error && it != end; it.increment(error)) {
    const std::string name = it->path().filename().string();
    if (!names.contains(name) && belongs_to_set(name)) removed.push_back(name);
  }
  std::sort(removed.begin(), removed.end());
  for (const std::string& name : removed) {
    fs::remove(folder / name, error);
    if (error) {
      return FailedPreconditionError(
          fmt::format("{}: cannot remove this file of an earlier set: {}", (folder / name).string(),
                      error.message()));
    }
  }
  RETURN_IF_ERROR(SyncPath(folder, true));
  return removed;
}

}  // namespace scanplan
