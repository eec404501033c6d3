#pragma once
// Private to nav_io: is a file a tofnav journal? Read through a read-only connection before
// the journal is opened for writing, so that nothing (no WAL switch, no schema) is ever
// written to another application's SQLite file.

#include <cstdint>
#include <filesystem>
#include <string>

#include "core/result.hpp"

namespace tofnav::nav::detail {

struct JournalIdentity {
  std::int64_t application_id = 0;  ///< the one a tofnav journal carries
  std::int64_t schema_version = 0;  ///< PRAGMA user_version of this tofnav's journals
  const char* schema_sql = "";      ///< the CREATE statements of its tables
};

/// ok: `path` is a journal of `identity` (same id, version and tables with the same columns),
/// or (when `empty_ok`) an SQLite file with nothing in it. Otherwise why not, prefixed "path: ".
Status check_journal_file(const std::filesystem::path& path, const JournalIdentity& identity,
                          bool empty_ok);

}  // namespace tofnav::nav::detail
