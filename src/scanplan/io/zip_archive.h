#pragma once

// ZIP archives (DJI's KMZ missions are ZIP files), written and read with
// zlib's minizip. Writing is deterministic: entries in the given order, deflated, every entry
// dated 1980-01-01 00:00 (the earliest DOS date), no extra fields, so the
// same entries always give the same bytes.

#include <string>
#include <string_view>
#include <vector>

#include "scanplan/util/status.h"

namespace scanplan {

struct ZipEntry {
  std::string name;   // path inside the archive, '/' separated ("wpmz/template.kml")
  std::string bytes;  // content
};

// The archive holding `entries` (no folder entries, as `zip -D` writes).
// INVALID_ARGUMENT for an empty, absolute or duplicate name or one with a
// ".." part; INTERNAL when minizip fails.
StatusOr<std::string> ZipArchive(const std::vector<ZipEntry>& entries);

// The entries of an archive, in its order, each checked against its CRC.
// DATA_LOSS naming `source` (a file name for messages) for bytes that are
// not a ZIP archive or a broken entry.
StatusOr<std::vector<ZipEntry>> UnzipArchive(const std::string& archive, std::string_view source);

}  // namespace scanplan
