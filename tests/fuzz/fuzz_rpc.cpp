// Every request message the server accepts, decoded from fuzzed bytes by the server itself
// and handed to its handlers. An input is up to four calls, each a method byte (which
// method of the Sweeps, Workers and Loop services, in the proto's order), a length byte and
// that many bytes of request, so sequences (submit, lease, report) are reached. The
// server runs in-process, called over loopback, on a scratch database emptied after each
// input so that inputs stay independent and a finding replays alone.
#include <google/protobuf/descriptor.h>
#include <google/protobuf/stubs/logging.h>
#include <grpcpp/generic/generic_stub.h>
#include <grpcpp/grpcpp.h>
#include <sqlite3.h>
#include <unistd.h>

#include <filesystem>
#include <string>
#include <vector>

#include "crosscut.grpc.pb.h"
#include "server/sweep_server.h"
#include "spdlog/spdlog.h"
#include "tests/fuzz/fuzz_target.h"
#include "tests/support/generic_call.h"

namespace {

struct Harness {
  std::string db_path;
  std::unique_ptr<crosscut::SweepServer> server;
  std::shared_ptr<grpc::Channel> channel;
  std::unique_ptr<grpc::GenericStub> stub;
  std::vector<std::pair<std::string, bool>> methods;  // "/pkg.Service/Method", streams its reply
  sqlite3* wiper = nullptr;
  std::vector<std::string> tables;

  ~Harness() {
    sqlite3_close(wiper);
    stub.reset();
    channel.reset();
    server.reset();  // Shutdown, then the database closed
    for (const char* suffix : {"", "-wal", "-shm", ".lock"})
      std::filesystem::remove(db_path + suffix);
  }

  Harness() {
    spdlog::set_level(spdlog::level::off);
    // Fuzzed strings are often not UTF-8; protobuf says so on every parse, at length.
    google::protobuf::SetLogHandler(
        [](google::protobuf::LogLevel, const char*, int, const std::string&) {});
    // In memory when /dev/shm is there: the database's I/O is not what is fuzzed.
    const std::filesystem::path dir = std::filesystem::is_directory("/dev/shm")
                                          ? std::filesystem::path("/dev/shm")
                                          : std::filesystem::temp_directory_path();
    db_path = (dir / ("crosscut_fuzz_rpc_" + std::to_string(::getpid()) + ".db")).string();
    for (const char* suffix : {"", "-wal", "-shm", ".lock"})
      std::filesystem::remove(db_path + suffix);
    crosscut::ServerOptions options;
    options.db_path = db_path;
    options.limits.max_jobs = 20;
    options.limits.max_particles = 1000;
    options.watch_interval_s = 0.001;
    server = std::move(*crosscut::SweepServer::Start(options));
    // Over loopback TCP, as clients and workers call it. (gRPC 1.51's in-process channel
    // leaks every call's arena, about 12 KB a call; TCP does not: heaptrack, RSS flat over
    // 3800 inputs.)
    channel = grpc::CreateChannel(server->address(), grpc::InsecureChannelCredentials());
    stub = std::make_unique<grpc::GenericStub>(channel);
    const google::protobuf::FileDescriptor* file =
        google::protobuf::DescriptorPool::generated_pool()
            ->FindServiceByName("crosscut.v1.Sweeps")
            ->file();
    for (int s = 0; s < file->service_count(); ++s) {
      for (int m = 0; m < file->service(s)->method_count(); ++m) {
        const google::protobuf::MethodDescriptor* method = file->service(s)->method(m);
        methods.emplace_back("/" + file->service(s)->full_name() + "/" + method->name(),
                             method->server_streaming());
      }
    }
    sqlite3_open(db_path.c_str(), &wiper);
    sqlite3_busy_timeout(wiper, 5000);
    sqlite3_exec(wiper, "PRAGMA foreign_keys=OFF", nullptr, nullptr, nullptr);
    sqlite3_stmt* q = nullptr;
    sqlite3_prepare_v2(wiper,
                       "SELECT name FROM sqlite_schema WHERE type = 'table' AND name NOT IN "
                       "('student_t95', 'model_versions') AND name NOT LIKE 'sqlite_%'",
                       -1, &q, nullptr);
    while (sqlite3_step(q) == SQLITE_ROW)
      tables.emplace_back(reinterpret_cast<const char*>(sqlite3_column_text(q, 0)));
    sqlite3_finalize(q);
  }

  // One call, its request the given bytes; how it ended does not matter, only that the
  // server survives it. A watch of a sweep that never ends would wait for ever: its
  // deadline is short.
  void Call(const std::string& method, bool streams, const std::string& request) {
    crosscut::testing::GenericCall(*stub, method, request,
                                   std::chrono::milliseconds(streams ? 5 : 2000));
  }

  // Empties the tables if the server wrote since the last wipe, in one transaction.
  void Wipe() {
    sqlite3_stmt* q = nullptr;
    sqlite3_prepare_v2(wiper, "PRAGMA data_version", -1, &q, nullptr);
    const int64_t version = sqlite3_step(q) == SQLITE_ROW ? sqlite3_column_int64(q, 0) : -1;
    sqlite3_finalize(q);
    if (version == wiped_at) return;  // nothing written by the server since
    std::string sql = "BEGIN IMMEDIATE;";
    for (const std::string& table : tables) sql += "DELETE FROM " + table + ";";
    sql += "DELETE FROM model_versions WHERE name != 'paper'; COMMIT;";
    sqlite3_exec(wiper, sql.c_str(), nullptr, nullptr, nullptr);
    // Our own commit does not move data_version for us: the value to compare with next.
    sqlite3_prepare_v2(wiper, "PRAGMA data_version", -1, &q, nullptr);
    wiped_at = sqlite3_step(q) == SQLITE_ROW ? sqlite3_column_int64(q, 0) : -1;
    sqlite3_finalize(q);
  }
  int64_t wiped_at = -1;
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  // Destroyed at exit, before LeakSanitizer's last check: the server shut down, its threads
  // joined (a harness left running had its gRPC threads reported as leaks at exit).
  static Harness instance;
  Harness* harness = &instance;
  size_t at = 0;
  for (int calls = 0; calls < 4 && at + 2 <= size; ++calls) {
    const auto& [method, streams] = harness->methods[data[at] % harness->methods.size()];
    const size_t length = std::min<size_t>(data[at + 1], size - at - 2);
    harness->Call(method, streams,
                  std::string(reinterpret_cast<const char*>(data + at + 2), length));
    at += 2 + length;
  }
  harness->Wipe();
  return 0;
}
