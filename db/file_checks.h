#pragma once
// What the results database checks of a file before trusting it with a sweep, and the
// consistent copy a running server can be backed up by. db/ alone touches the file.
#include <cstdint>
#include <string>

#include "absl/status/statusor.h"

struct sqlite3;

namespace crosscut::db {

// crosscut's mark in the SQLite header (PRAGMA application_id, offset 68): "CROS".
inline constexpr int32_t kApplicationId = 0x43524F53;

// OK for an empty new file and for a crosscut database of a schema this build knows
// (user_version <= latest). Otherwise FailedPrecondition naming the file and what it is:
// not SQLite, another program's SQLite database, or a newer crosscut's.
absl::Status CheckIsResultsDb(sqlite3* db, const std::string& path, int latest);

// DataLoss naming the file and SQLite's first findings when PRAGMA integrity_check fails.
absl::Status CheckIntegrity(sqlite3* db, const std::string& path);

// Marks a database as crosscut's (those made before the mark get it on their next open).
absl::Status StampApplicationId(sqlite3* db);

struct BackupReport {
  int64_t pages = 0;
  int64_t bytes = 0;
};

// A consistent copy of the results database at `source` into `dest`, while a server
// serves it or not: SQLite's online backup in one read transaction (under WAL the server
// writes on meanwhile), then the copy's own integrity check. Written to dest + ".tmp" and
// renamed, so `dest` is a whole, checked copy or is not there.
absl::StatusOr<BackupReport> BackupDatabase(const std::string& source, const std::string& dest);

}  // namespace crosscut::db
