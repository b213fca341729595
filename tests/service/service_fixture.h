#pragma once
// A fixture for the integration tests: a scratch directory, a crosscut-server and
// crosscut-worker processes on 127.0.0.1, the crosscut client, and SQL on the server's
// database. Logs are kept when a test fails.
#include <gtest/gtest.h>
#include <sqlite3.h>

#include <chrono>
#include <filesystem>
#include <memory>
#include <regex>
#include <thread>

#include "tests/service/process.h"

namespace crosscut::testing {

class ServiceTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("crosscut_itest_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override {
    workers_.clear();
    server_.reset();
    if (!HasFailure())
      std::filesystem::remove_all(dir_);
    else
      std::cerr << "logs kept in " << dir_ << "\n";
  }
  std::string Path(const std::string& name) const { return (dir_ / name).string(); }

  // Starts the server on `port` (0: any) and waits until it listens.
  void StartServer(int port, std::vector<std::string> extra = {}) {
    std::filesystem::remove(Path("port"));
    std::vector<std::string> args = {"--listen",    "127.0.0.1:" + std::to_string(port),
                                     "--db",        Path(db_file_),
                                     "--port-file", Path("port")};
    args.insert(args.end(), extra.begin(), extra.end());
    server_ = std::make_unique<Process>(CROSSCUT_SERVER_BIN, args, Path("server.log"));
    ASSERT_TRUE(WaitFor([&] { return std::filesystem::exists(Path("port")); }, 30))
        << server_->Log();
    port_ = std::stoi(ReadAll(Path("port")));
  }
  std::string Address() const { return "127.0.0.1:" + std::to_string(port_); }
  void StartWorker(const std::string& name, int jobs = 1, std::vector<std::string> extra = {}) {
    std::vector<std::string> args = {"--server", Address(), "--jobs", std::to_string(jobs),
                                     "--threads", "1",       "--name", name,
                                     "--log-level", "info"};
    args.insert(args.end(), extra.begin(), extra.end());
    workers_.push_back(std::make_unique<Process>(CROSSCUT_WORKER_BIN, args, Path(name + ".log")));
  }
  // The client; its stdout.
  std::string Client(const std::vector<std::string>& args, int expected_code = 0) {
    const std::string out = Path("client.out");
    std::vector<std::string> all = {"--log-level", "warn"};
    all.insert(all.end(), args.begin(), args.end());
    const int code = RunCommand(CROSSCUT_CLI_BIN, all, out, Path("client.log"));
    EXPECT_EQ(code, expected_code) << ReadAll(Path("client.log"));
    return ReadAll(out);
  }
  // "paper" is the paper's preset at smoke with `replicates` seeds per level.
  int64_t Submit(const std::string& spec_or_preset, int replicates = 3) {
    std::vector<std::string> args = {"submit", "--server", Address()};
    if (spec_or_preset == "paper") {
      args.insert(args.end(), {"--preset", "paper", "--scale", "smoke", "--replicates",
                               std::to_string(replicates)});
    } else {
      args.push_back(spec_or_preset);
    }
    const std::string out = Client(args);
    const size_t last = out.find_last_not_of('\n');
    const size_t line = out.rfind('\n', last);
    return std::stoll(out.substr(line == std::string::npos ? 0 : line + 1));
  }
  std::string WriteSpec(const std::string& name, const std::string& yaml) {
    std::ofstream(Path(name)) << yaml;
    return Path(name);
  }
  // The first column of the first row of `sql` on the server's database (or `file`), read
  // the way a dashboard does: a read-only connection beside the server's writer.
  int64_t Query(const std::string& sql, const std::string& file = "") {
    sqlite3* db = nullptr;
    sqlite3_open_v2(Path(file.empty() ? db_file_ : file).c_str(), &db, SQLITE_OPEN_READONLY,
                    nullptr);
    sqlite3_busy_timeout(db, 5000);
    sqlite3_stmt* stmt = nullptr;
    int64_t value = -1;
    if (sqlite3_prepare_v2(db, sql.c_str(), -1, &stmt, nullptr) == SQLITE_OK &&
        sqlite3_step(stmt) == SQLITE_ROW) {
      value = sqlite3_column_int64(stmt, 0);
    }
    sqlite3_finalize(stmt);
    sqlite3_close(db);
    return value;
  }
  int Count(const std::string& text, const std::string& pattern) {
    const std::regex re(pattern);
    return static_cast<int>(
        std::distance(std::sregex_iterator(text.begin(), text.end(), re), std::sregex_iterator()));
  }
  // The "job N done in" lines of every worker's log. A worker writes the line once the
  // server has taken its report, so a sweep can be seen done a moment before its last line
  // is written: the count is read again, for up to 5 s, until it reaches `expected`.
  int DoneLines(int expected) {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(5);
    for (;;) {
      int n = 0;
      for (const auto& entry : std::filesystem::directory_iterator(dir_)) {
        if (entry.path().extension() == ".log" &&
            entry.path().stem().string().rfind("worker", 0) == 0) {
          n += Count(ReadAll(entry.path().string()), R"(job \d+ done in)");
        }
      }
      if (n >= expected || std::chrono::steady_clock::now() > deadline) return n;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  }

  std::filesystem::path dir_;
  std::string db_file_ = "results.db";  // the server's database, in dir_
  std::unique_ptr<Process> server_;
  std::vector<std::unique_ptr<Process>> workers_;
  int port_ = 0;
};

}  // namespace crosscut::testing
