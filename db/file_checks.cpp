#include "db/file_checks.h"

#include <sqlite3.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <vector>

#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "db/sqlite_statement.h"

namespace crosscut::db {
namespace {

using sqlite::Statement;

// The first column of every row of `sql`, as text; the error (say, SQLITE_NOTADB) else.
absl::StatusOr<std::vector<std::string>> Column(sqlite3* db, const char* sql) {
  Statement q(db, sql);
  std::vector<std::string> values;
  while (q.Step()) values.push_back(q.Text(0));
  if (!q.status().ok()) return q.status();
  return values;
}

int64_t FirstInt(const std::vector<std::string>& values) {
  return values.empty() ? 0 : std::stoll(values.front());
}

}  // namespace

absl::Status CheckIsResultsDb(sqlite3* db, const std::string& path, int latest) {
  // The first read of the file: a file that is not SQLite fails here, before any pragma
  // could write to it.
  absl::StatusOr<std::vector<std::string>> tables =
      Column(db, "SELECT name FROM sqlite_schema WHERE type = 'table' ORDER BY name");
  if (!tables.ok()) {
    if (sqlite3_extended_errcode(db) == SQLITE_NOTADB) {
      return absl::FailedPreconditionError(
          absl::StrFormat("results db: %s is not a SQLite database (%s); is --db the right file?",
                          path, sqlite3_errmsg(db)));
    }
    return tables.status();
  }
  absl::StatusOr<std::vector<std::string>> id = Column(db, "PRAGMA application_id");
  if (!id.ok()) return id.status();
  absl::StatusOr<std::vector<std::string>> version = Column(db, "PRAGMA user_version");
  if (!version.ok()) return version.status();
  const int64_t application_id = FirstInt(*id), schema = FirstInt(*version);
  if (application_id != 0 && application_id != kApplicationId) {
    return absl::FailedPreconditionError(absl::StrFormat(
        "results db: %s is another program's SQLite database (application_id=0x%08x, "
        "crosscut's is 0x%08x); use another --db",
        path, static_cast<uint32_t>(application_id), static_cast<uint32_t>(kApplicationId)));
  }
  const auto has = [&](const char* name) {
    return std::find(tables->begin(), tables->end(), name) != tables->end();
  };
  const bool empty = tables->empty() && schema == 0;
  if (!empty && !(schema > 0 && has("sweeps") && has("jobs"))) {
    const std::string listed =
        tables->size() <= 5 ? absl::StrJoin(*tables, ", ")
                            : absl::StrJoin(tables->begin(), tables->begin() + 5, ", ") + ", ...";
    return absl::FailedPreconditionError(absl::StrFormat(
        "results db: %s is a SQLite database but not crosscut's (user_version=%d, tables: %s); "
        "use another --db",
        path, schema, listed.empty() ? "none" : listed));
  }
  if (schema > latest) {
    return absl::FailedPreconditionError(absl::StrFormat(
        "results db: %s has schema version %d, newer than this build knows (%d); use a newer "
        "crosscut",
        path, schema, latest));
  }
  return absl::OkStatus();
}

absl::Status CheckIntegrity(sqlite3* db, const std::string& path) {
  absl::StatusOr<std::vector<std::string>> findings = Column(db, "PRAGMA integrity_check(5)");
  if (!findings.ok()) {  // so damaged that the check itself cannot read it
    return absl::DataLossError(
        absl::StrFormat("results db: %s fails PRAGMA integrity_check: %s; restore a backup "
                        "(crosscut-server --backup) or use another --db",
                        path, sqlite3_errmsg(db)));
  }
  if (findings->size() == 1 && findings->front() == "ok") return absl::OkStatus();
  return absl::DataLossError(
      absl::StrFormat("results db: %s fails PRAGMA integrity_check: %s; restore a backup "
                      "(crosscut-server --backup) or use another --db",
                      path, absl::StrJoin(*findings, "; ")));
}

absl::Status StampApplicationId(sqlite3* db) {
  absl::StatusOr<std::vector<std::string>> id = Column(db, "PRAGMA application_id");
  if (!id.ok()) return id.status();
  if (FirstInt(*id) == kApplicationId) return absl::OkStatus();  // no write: a full disk opens
  return sqlite::Exec(db, absl::StrFormat("PRAGMA application_id=%d", kApplicationId).c_str());
}

absl::StatusOr<BackupReport> BackupDatabase(const std::string& source, const std::string& dest) {
  if (!std::filesystem::exists(source)) {
    return absl::NotFoundError(absl::StrFormat("backup: %s: no such file", source));
  }
  const std::string tmp = dest + ".tmp";
  std::filesystem::remove(tmp);
  sqlite3* from = nullptr;
  sqlite3* to = nullptr;
  const auto close = [&] {
    sqlite3_close(from);
    sqlite3_close(to);
  };
  if (sqlite3_open_v2(source.c_str(), &from, SQLITE_OPEN_READONLY, nullptr) != SQLITE_OK) {
    const std::string why = sqlite3_errmsg(from);
    close();
    return absl::UnavailableError(absl::StrFormat("backup: cannot open %s: %s", source, why));
  }
  sqlite3_busy_timeout(from, 5000);
  if (absl::Status s = CheckIsResultsDb(from, source, 1 << 30); !s.ok()) {
    close();
    return s;
  }
  if (sqlite3_open_v2(tmp.c_str(), &to, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE, nullptr) !=
      SQLITE_OK) {
    const std::string why = sqlite3_errmsg(to);
    close();
    std::filesystem::remove(tmp);
    return absl::UnavailableError(absl::StrFormat("backup: cannot create %s: %s", tmp, why));
  }
  // One step of every page: one read transaction, so the copy is one moment's database.
  sqlite3_backup* backup = sqlite3_backup_init(to, "main", from, "main");
  int rc = backup != nullptr ? sqlite3_backup_step(backup, -1) : sqlite3_errcode(to);
  BackupReport report;
  if (backup != nullptr) report.pages = sqlite3_backup_pagecount(backup);
  sqlite3_backup_finish(backup);
  absl::Status status = absl::OkStatus();
  if (rc != SQLITE_DONE) {
    status = sqlite::SqliteStatus(to, rc, "backup of " + source, sqlite3_errstr(rc));
  } else {
    status = CheckIntegrity(to, tmp);
  }
  close();
  if (!status.ok()) {
    std::filesystem::remove(tmp);
    return status;
  }
  std::error_code error;
  std::filesystem::rename(tmp, dest, error);
  if (error) {
    std::filesystem::remove(tmp);
    return absl::UnavailableError(
        absl::StrFormat("backup: cannot rename %s to %s: %s", tmp, dest, error.message()));
  }
  report.bytes = static_cast<int64_t>(std::filesystem::file_size(dest));
  return report;
}

}  // namespace crosscut::db
