#pragma once
// The results database's SQLite helpers, for its .cpp files only: a prepared statement
// with positional binds, one-shot execution and a BEGIN IMMEDIATE transaction.
#include <sqlite3.h>

#include <optional>
#include <string>

#include "absl/status/status.h"
#include "absl/strings/str_format.h"

namespace crosscut::db::sqlite {

// A failed SQLite call as a status, by what it means to the caller: a full disk (or the
// database at its size cap, max_page_count) is ResourceExhausted, to retry once there is
// space; a damaged file is DataLoss; the rest is Internal. Each names the file.
inline absl::Status SqliteStatus(sqlite3* db, int rc, const std::string& what,
                                 const std::string& detail) {
  const char* file = sqlite3_db_filename(db, "main");
  const std::string name = file != nullptr && *file != '\0' ? file : "(in memory)";
  switch (rc & 0xff) {
    case SQLITE_FULL:
      return absl::ResourceExhaustedError(absl::StrFormat(
          "results db: %s is full (%s: %s): the disk is full or the database is at its size "
          "cap; nothing of this change was stored",
          name, what, detail));
    case SQLITE_CORRUPT:
    case SQLITE_NOTADB:
      return absl::DataLossError(
          absl::StrFormat("results db: %s is damaged (%s: %s)", name, what, detail));
    default:
      return absl::InternalError(absl::StrFormat("results db: %s: %s", what, detail));
  }
}

inline absl::Status SqlError(sqlite3* db, const std::string& what) {
  return SqliteStatus(db, sqlite3_extended_errcode(db), what, sqlite3_errmsg(db));
}

// A prepared statement with positional binds; finalized on scope exit.
class Statement {
 public:
  Statement(sqlite3* db, const char* sql) : db_(db) {
    if (sqlite3_prepare_v2(db, sql, -1, &stmt_, nullptr) != SQLITE_OK) {
      status_ = SqlError(db, std::string("prepare ") + sql);
    }
  }
  ~Statement() { sqlite3_finalize(stmt_); }
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;

  const absl::Status& status() const { return status_; }
  Statement& Bind(int64_t v) { return Check(sqlite3_bind_int64(stmt_, ++next_, v)); }
  Statement& Bind(int v) { return Bind(static_cast<int64_t>(v)); }
  Statement& Bind(bool v) { return Bind(static_cast<int64_t>(v)); }
  Statement& Bind(uint64_t v) { return Bind(static_cast<int64_t>(v)); }
  Statement& Bind(double v) { return Check(sqlite3_bind_double(stmt_, ++next_, v)); }
  Statement& Bind(const std::string& v) {
    return Check(
        sqlite3_bind_text(stmt_, ++next_, v.data(), static_cast<int>(v.size()), SQLITE_TRANSIENT));
  }
  Statement& BindBlob(const std::string& v) {
    return Check(
        sqlite3_bind_blob(stmt_, ++next_, v.data(), static_cast<int>(v.size()), SQLITE_TRANSIENT));
  }
  Statement& BindNull() { return Check(sqlite3_bind_null(stmt_, ++next_)); }
  Statement& Bind(const std::optional<double>& v) { return v ? Bind(*v) : BindNull(); }

  // True while there is a row; false at the end (or on error: see status()).
  bool Step() {
    if (!status_.ok()) return false;
    const int rc = sqlite3_step(stmt_);
    if (rc == SQLITE_ROW) return true;
    if (rc != SQLITE_DONE) status_ = SqlError(db_, "step");
    return false;
  }
  absl::Status Run() {
    while (Step()) {
    }
    return status_;
  }
  int64_t Int(int col) const { return sqlite3_column_int64(stmt_, col); }
  double Real(int col) const { return sqlite3_column_double(stmt_, col); }
  bool IsNull(int col) const { return sqlite3_column_type(stmt_, col) == SQLITE_NULL; }
  std::string Text(int col) const {
    const auto* p = reinterpret_cast<const char*>(sqlite3_column_text(stmt_, col));
    return p ? std::string(p, sqlite3_column_bytes(stmt_, col)) : std::string();
  }
  std::string Blob(int col) const {
    const auto* p = static_cast<const char*>(sqlite3_column_blob(stmt_, col));
    return p ? std::string(p, sqlite3_column_bytes(stmt_, col)) : std::string();
  }

 private:
  Statement& Check(int rc) {
    if (rc != SQLITE_OK && status_.ok()) status_ = SqlError(db_, "bind");
    return *this;
  }
  sqlite3* db_;
  sqlite3_stmt* stmt_ = nullptr;
  int next_ = 0;
  absl::Status status_;
};

inline absl::Status Exec(sqlite3* db, const char* sql) {
  char* message = nullptr;
  if (const int rc = sqlite3_exec(db, sql, nullptr, nullptr, &message); rc != SQLITE_OK) {
    const std::string text = message ? message : sqlite3_errstr(rc);
    sqlite3_free(message);
    return SqliteStatus(db, rc, sql, text);
  }
  return absl::OkStatus();
}

// BEGIN IMMEDIATE (the write lock at once, so two writers never deadlock on upgrade);
// rolls back unless committed.
class Transaction {
 public:
  explicit Transaction(sqlite3* db) : db_(db) { status_ = Exec(db, "BEGIN IMMEDIATE"); }
  ~Transaction() {
    if (status_.ok() && !committed_) Exec(db_, "ROLLBACK").IgnoreError();
  }
  const absl::Status& status() const { return status_; }
  // A COMMIT that fails (a full disk) leaves the transaction open: the destructor then
  // rolls it back, so the connection is not left inside it.
  absl::Status Commit() {
    absl::Status s = Exec(db_, "COMMIT");
    committed_ = s.ok();
    return s;
  }

 private:
  sqlite3* db_;
  absl::Status status_;
  bool committed_ = false;
};

}  // namespace crosscut::db::sqlite
