// One server per port and per database, with real processes: a second crosscut-server
// on a port or a DB file another one holds must not start (it would split the clients,
// or write the file behind the first one's back), and must say who holds it.
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>

#include <filesystem>

#include "tests/service/service_fixture.h"

namespace crosscut {
namespace {

using testing::Process;
using testing::ServiceTest;
using testing::WaitFor;

// Starts a second server; true once it has exited (false if it listens instead).
bool SecondServerExits(Process& second, const std::string& port_file) {
  EXPECT_TRUE(second.started());
  EXPECT_TRUE(
      WaitFor([&] { return second.Wait(0) >= 0 || std::filesystem::exists(port_file); }, 30));
  return second.Wait(0) >= 0;
}

TEST_F(ServiceTest, ASecondServerOnAUsedPortRefusesToStartNamingTheAddress) {
  StartServer(0);
  Process second(
      CROSSCUT_SERVER_BIN,
      {"--listen", Address(), "--db", Path("other.db"), "--port-file", Path("other.port")},
      Path("second.log"));
  ASSERT_TRUE(SecondServerExits(second, Path("other.port"))) << second.Log();
  EXPECT_EQ(second.Wait(), 1);
  EXPECT_NE(second.Log().find("server: cannot listen on " + Address() +
                              ": the address is in use (another crosscut-server?)"),
            std::string::npos)
      << second.Log();
  // The first one still serves.
  EXPECT_NE(Client({"status", "--server", Address()}).find("sweep"), std::string::npos);
}

TEST_F(ServiceTest, ASecondServerOnAHeldDbRefusesToStartNamingTheFileAndTheHolder) {
  StartServer(0);
  Process second(
      CROSSCUT_SERVER_BIN,
      {"--listen", "127.0.0.1:0", "--db", Path("results.db"), "--port-file", Path("other.port")},
      Path("second.log"));
  ASSERT_TRUE(SecondServerExits(second, Path("other.port"))) << second.Log();
  EXPECT_EQ(second.Wait(), 1);
  EXPECT_NE(second.Log().find(
                "results db: " + Path("results.db") + " is held by another crosscut-server (pid " +
                std::to_string(server_->pid()) + ", listening on " + Address() + ", since "),
            std::string::npos)
      << second.Log();
  EXPECT_NE(second.Log().find("; stop it or use --db OTHER"), std::string::npos) << second.Log();
  // crosscut run embeds a server: it too refuses the held file, before running anything.
  const std::string spec = WriteSpec("drops.yaml", "scenario: sphere_drop\nreplicates: 1\n");
  Client({"run", spec, "--db", Path("results.db"), "--quiet"}, 1);
  EXPECT_NE(testing::ReadAll(Path("client.log"))
                .find("run: results db: " + Path("results.db") +
                      " is held by another crosscut-server (pid " + std::to_string(server_->pid())),
            std::string::npos)
      << testing::ReadAll(Path("client.log"));
  EXPECT_EQ(Query("SELECT COUNT(*) FROM sweeps"), 0);
}

TEST_F(ServiceTest, AServerKilledByKill9LeavesItsDbToTheNextServer) {
  StartServer(0);
  const int64_t sweep = Submit(WriteSpec("drops.yaml", "scenario: sphere_drop\nreplicates: 2\n"));
  server_->Kill(SIGKILL);
  StartServer(0);  // the kernel dropped the dead server's lock
  StartWorker("worker-after");
  Client({"watch", std::to_string(sweep), "--server", Address(), "--quiet"});
  EXPECT_EQ(Query("SELECT COUNT(*) FROM results"), 2);
}

// A port nothing listens on: one the system just gave out and took back.
int FreePort() {
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  socklen_t size = sizeof a;
  if (bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0 ||
      getsockname(fd, reinterpret_cast<sockaddr*>(&a), &size) != 0) {
    close(fd);
    return 0;
  }
  close(fd);
  return ntohs(a.sin_port);
}

TEST_F(ServiceTest, AClientOrWorkerFindingNoServerSaysWhereItLookedAndHowToStartOne) {
  port_ = FreePort();
  ASSERT_GT(port_, 0);
  const std::string hint =
      "start one with crosscut-server --listen " + Address() + " --db FILE, or pass --server";
  Client({"status", "--server", Address()}, 1);
  std::string log = testing::ReadAll(Path("client.log"));
  EXPECT_NE(log.find("status: cannot reach a crosscut-server at " + Address()), std::string::npos)
      << log;
  EXPECT_NE(log.find(hint), std::string::npos) << log;
  // watch waits for a server that went away, then gives up saying the same.
  Client({"watch", "1", "--server", Address(), "--reconnect", "1"}, 1);
  log = testing::ReadAll(Path("client.log"));
  EXPECT_EQ(Count(log, "cannot reach a crosscut-server at " + Address()), 3) << log;
  EXPECT_EQ(Count(log, hint), 2) << log;  // status, and watch when it gives up
  StartWorker("worker-alone");
  EXPECT_TRUE(WaitFor(
      [&] {
        const std::string w = testing::ReadAll(Path("worker-alone.log"));
        return w.find("cannot reach a crosscut-server at " + Address()) != std::string::npos &&
               w.find(hint) != std::string::npos;
      },
      30))
      << workers_[0]->Log();
}

}  // namespace
}  // namespace crosscut
