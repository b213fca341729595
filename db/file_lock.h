#pragma once
// An exclusive lock on a file, held as long as the FileLock lives, with a note from its
// holder for whoever finds it taken (who holds it, since when). flock(2): the kernel
// drops the lock when the holder's process ends, however it ends (kill -9 too), so a
// crash never leaves a stale lock. flock locks belong to an open file description: a
// second TryLock of the same file conflicts even within one process.
#include <memory>
#include <string>

#include "absl/status/statusor.h"

namespace crosscut::db {

class FileLock;

struct LockAttempt {
  std::unique_ptr<FileLock> lock;  // null: another holds the file
  std::string holder;              // then the note it left (empty if none yet)
};

class FileLock {
 public:
  // Takes the lock on `path` (created if missing) without waiting and writes `note` into
  // the file. An error only when the file cannot be opened or locked at all.
  static absl::StatusOr<LockAttempt> TryLock(const std::string& path, const std::string& note);
  ~FileLock();
  FileLock(const FileLock&) = delete;
  FileLock& operator=(const FileLock&) = delete;

  // Replaces the note, e.g. once the holder knows its address.
  absl::Status SetNote(const std::string& note);
  const std::string& path() const { return path_; }

 private:
  FileLock(std::string path, int fd) : path_(std::move(path)), fd_(fd) {}
  std::string path_;
  int fd_;
};

}  // namespace crosscut::db
