#pragma once

// File helpers shared by the io readers and writers: checks with messages
// that name the file, whole-file reads, and atomic writes (a reader never
// sees a half-written file; an interrupted run leaves the old file or the
// new one, never a mix).

#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "scanplan/util/status.h"

namespace scanplan {

// OK when `path` names an existing regular file (or a link to one); NOT_FOUND
// "<path>: no such file" when it does not exist, INVALID_ARGUMENT
// "<path>: is a folder, expected a <what> file" when it is a folder or
// another non-regular file. `what` names the kind ("mesh", "image").
Status CheckRegularFile(const std::filesystem::path& path, std::string_view what);

// The whole content of the regular file `path`. Errors as CheckRegularFile,
// plus FAILED_PRECONDITION when it cannot be read (permissions).
StatusOr<std::vector<uint8_t>> ReadFileBytes(const std::filesystem::path& path,
                                             std::string_view what);
// The same as text.
StatusOr<std::string> ReadTextFile(const std::filesystem::path& path, std::string_view what);

// `path`'s extension in lower case with its dot (".jpg"), or "" when none.
std::string LowerExtension(const std::filesystem::path& path);

// Produces `path` atomically and durably: creates missing parent folders,
// calls `write(temporary)` for "<stem>.tmp-<pid><extension>" in the same
// folder (the extension is kept, so writers that choose the format by it
// work), flushes it to disk (fsync), renames it over `path` and flushes the
// folder, so a crash or power loss leaves the old file or the new one.
// Temporaries of the same file left by a killed process (a pid no longer
// running) are removed first; an interrupted scanplan removes its own
// (util/interrupt.h). Returns write's error, or FAILED_PRECONDITION naming
// the path when a folder, the sync or the rename fails; the temporary file
// is removed on any failure.
Status WriteAtomicallyWith(
    const std::filesystem::path& path,
    const std::function<Status(const std::filesystem::path& temporary)>& write);

// WriteAtomicallyWith for a byte string.
Status WriteFileAtomically(const std::filesystem::path& path, std::string_view content);

// One file of a set: a name inside the set's folder and its bytes.
struct NamedFile {
  std::string name;
  std::string bytes;
};

// Replaces a set of files in `folder` as a whole, so that no file of an
// earlier, larger set survives beside the new one (a 4-flight export over a
// 7-flight one left flights 5-7 for a pilot to fly): every file is written
// to its temporary and synced first (any error removes them all and leaves
// the folder as it was), then all are renamed into place, then every other
// entry of the folder for which `belongs_to_set(name)` holds is removed.
// Returns the names removed, sorted. Errors: FAILED_PRECONDITION naming the
// file; INVALID_ARGUMENT for a name with a '/' or two files of one name.
StatusOr<std::vector<std::string>> ReplaceFileSet(
    const std::filesystem::path& folder, const std::vector<NamedFile>& files,
    const std::function<bool(std::string_view name)>& belongs_to_set);

}  // namespace scanplan
