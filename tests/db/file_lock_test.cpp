// The lock of the results database's one writer: refused while held, in this process or
// another, with the holder's note; free again once released, or once its holder is killed.
#include "db/file_lock.h"

#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>

namespace crosscut::db {
namespace {

class FileLockTest : public ::testing::Test {
 protected:
  void SetUp() override {
    path_ = (std::filesystem::temp_directory_path() /
             ("crosscut_lock_test_" + std::to_string(::getpid()) + "_" +
              ::testing::UnitTest::GetInstance()->current_test_info()->name() + ".lock"))
                .string();
    std::filesystem::remove(path_);
  }
  void TearDown() override { std::filesystem::remove(path_); }
  std::string path_;
};

TEST_F(FileLockTest, ASecondLockOfTheSameFileInOneProcessIsRefusedNamingTheHolder) {
  absl::StatusOr<LockAttempt> first = FileLock::TryLock(path_, "first (pid 1)");
  ASSERT_TRUE(first.ok()) << first.status();
  ASSERT_NE(first->lock, nullptr);
  absl::StatusOr<LockAttempt> second = FileLock::TryLock(path_, "second");
  ASSERT_TRUE(second.ok()) << second.status();
  EXPECT_EQ(second->lock, nullptr);
  EXPECT_EQ(second->holder, "first (pid 1)");
}

TEST_F(FileLockTest, AReleasedLockIsFreeAndTheNewHolderReplacesTheNote) {
  auto first = FileLock::TryLock(path_, "a long note from the first holder");
  ASSERT_TRUE(first.ok() && first->lock) << first.status();
  first->lock.reset();
  auto second = FileLock::TryLock(path_, "short");
  ASSERT_TRUE(second.ok() && second->lock) << second.status();
  auto third = FileLock::TryLock(path_, "third");
  ASSERT_TRUE(third.ok()) << third.status();
  EXPECT_EQ(third->lock, nullptr);
  EXPECT_EQ(third->holder, "short");
  ASSERT_TRUE(second->lock->SetNote("updated").ok());
  EXPECT_EQ(FileLock::TryLock(path_, "fourth")->holder, "updated");
}

TEST_F(FileLockTest, ALockHeldByAnotherProcessIsRefusedAndFreedWhenThatProcessIsKilled) {
  int ready[2];
  ASSERT_EQ(pipe(ready), 0);
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    // Only system calls here: the child of a threaded test binary must not allocate.
    const int fd = open(path_.c_str(), O_RDWR | O_CREAT, 0644);
    if (fd < 0 || flock(fd, LOCK_EX | LOCK_NB) != 0) _exit(1);
    const char note[] = "the child\n";
    if (write(fd, note, sizeof note - 1) < 0 || write(ready[1], "x", 1) != 1) _exit(1);
    pause();
    _exit(0);
  }
  char byte = 0;
  ASSERT_EQ(read(ready[0], &byte, 1), 1);
  auto held = FileLock::TryLock(path_, "parent");
  ASSERT_TRUE(held.ok()) << held.status();
  EXPECT_EQ(held->lock, nullptr);
  EXPECT_EQ(held->holder, "the child");
  kill(child, SIGKILL);
  int status = 0;
  ASSERT_EQ(waitpid(child, &status, 0), child);
  auto freed = FileLock::TryLock(path_, "parent");
  ASSERT_TRUE(freed.ok()) << freed.status();
  EXPECT_NE(freed->lock, nullptr);
  close(ready[0]);
  close(ready[1]);
}

TEST_F(FileLockTest, AFileThatCannotBeCreatedIsAnErrorNamingIt) {
  const std::string path = path_ + ".missing/x.lock";
  auto lock = FileLock::TryLock(path, "note");
  ASSERT_FALSE(lock.ok());
  EXPECT_NE(lock.status().message().find("lock " + path + ": cannot open it"), std::string::npos)
      << lock.status();
}

}  // namespace
}  // namespace crosscut::db
