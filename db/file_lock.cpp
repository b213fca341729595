#include "db/file_lock.h"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "absl/strings/str_format.h"

namespace crosscut::db {
namespace {

absl::Status LockError(const std::string& path, const char* what) {
  return absl::UnavailableError(
      absl::StrFormat("lock %s: cannot %s it: %s", path, what, std::strerror(errno)));
}

std::string ReadNote(int fd) {
  char buffer[4096];
  const ssize_t n = pread(fd, buffer, sizeof buffer, 0);
  std::string note(buffer, n > 0 ? static_cast<size_t>(n) : 0);
  while (!note.empty() && (note.back() == '\n' || note.back() == '\0')) note.pop_back();
  return note;
}

}  // namespace

absl::StatusOr<LockAttempt> FileLock::TryLock(const std::string& path, const std::string& note) {
  // Close-on-exec: a child process must not inherit (and so keep) the lock.
  const int fd = open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd < 0) return LockError(path, "open");
  int rc;
  do {
    rc = flock(fd, LOCK_EX | LOCK_NB);
  } while (rc != 0 && errno == EINTR);
  if (rc != 0) {
    if (errno != EWOULDBLOCK) {
      absl::Status error = LockError(path, "lock");
      close(fd);
      return error;
    }
    LockAttempt held;
    held.holder = ReadNote(fd);
    close(fd);
    return held;
  }
  // The file is left in place when the lock is released: unlinking it would let a
  // process that opened the old file and one that creates a new one both "hold" it.
  LockAttempt taken;
  taken.lock.reset(new FileLock(path, fd));
  if (absl::Status s = taken.lock->SetNote(note); !s.ok()) return s;
  return taken;
}

absl::Status FileLock::SetNote(const std::string& note) {
  // Written over the old note, then cut to length, so that a reader never finds it empty.
  const std::string text = note + "\n";
  if (pwrite(fd_, text.data(), text.size(), 0) != static_cast<ssize_t>(text.size()) ||
      ftruncate(fd_, static_cast<off_t>(text.size())) != 0) {
    return LockError(path_, "write a note in");
  }
  return absl::OkStatus();
}

FileLock::~FileLock() { close(fd_); }

}  // namespace crosscut::db
