#include "client/service_client.h"

#include <unistd.h>

#include <chrono>
#include <fstream>
#include <iostream>
#include <sstream>
#include <thread>

#include "fmt/format.h"
#include "proto/credentials.h"
#include "proto/unreachable.h"

namespace crosscut {

absl::StatusOr<std::string> ReadText(const std::string& path, const std::string& option) {
  std::ifstream in(path);
  if (!in) return absl::NotFoundError(fmt::format("{}={}: cannot read the file", option, path));
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

absl::StatusOr<Client> Client::Connect(const Connection& c) {
  Client client;
  client.deadline_s_ = c.deadline_s;
  client.server_ = c.server;
  if (!c.token_file.empty()) {
    absl::StatusOr<std::string> token = crosscut::ReadBearerTokenFile(c.token_file);
    if (!token.ok()) return token.status();
    client.token_ = *token;
  }
  std::shared_ptr<grpc::ChannelCredentials> credentials = grpc::InsecureChannelCredentials();
  if (!c.tls_ca.empty()) {
    absl::StatusOr<std::string> pem = crosscut::ReadPemFile(c.tls_ca, "--tls-ca");
    if (!pem.ok()) return pem.status();
    grpc::SslCredentialsOptions ssl;
    ssl.pem_root_certs = *pem;
    credentials = grpc::SslCredentials(ssl);
  }
  std::shared_ptr<grpc::Channel> channel = grpc::CreateChannel(c.server, credentials);
  client.sweeps_ = v1::Sweeps::NewStub(channel);
  client.loop_ = v1::Loop::NewStub(channel);
  return client;
}

std::unique_ptr<grpc::ClientContext> Client::Context(double deadline_s) const {
  auto context = std::make_unique<grpc::ClientContext>();
  const double seconds = deadline_s > 0 ? deadline_s : deadline_s_;
  context->set_deadline(std::chrono::system_clock::now() +
                        std::chrono::milliseconds(static_cast<int64_t>(1000 * seconds)));
  if (!token_.empty()) context->AddMetadata(kAuthorizationMetadataKey, BearerMetadataValue(token_));
  return context;
}

int Fail(const std::string& what, const grpc::Status& s, const std::string& server) {
  if (s.error_code() == grpc::StatusCode::UNAVAILABLE) {
    std::cerr << what << ": " << UnreachableServer(server, s.error_message()) << "; "
              << StartServerHint(server) << " (gRPC status " << static_cast<int>(s.error_code())
              << ")\n";
    return 1;
  }
  std::cerr << what << ": " << s.error_message() << " (gRPC status "
            << static_cast<int>(s.error_code()) << ")\n";
  return s.error_code() == grpc::StatusCode::INVALID_ARGUMENT ? 2 : 1;
}

int SubmitYaml(Client& client, const std::string& spec, int64_t* sweep_id,
               const std::string& source) {
  v1::SubmitSweepRequest request;
  request.set_spec_yaml(spec);
  request.set_spec_source(source);
  v1::SubmitSweepResponse response;
  grpc::Status s = client.sweeps().SubmitSweep(client.Context().get(), request, &response);
  if (!s.ok()) return Fail("submit", s, client.server());
  *sweep_id = response.sweep_id();
  std::cerr << fmt::format("submit: sweep {} queued, {} jobs (spec {})\n", response.sweep_id(),
                           response.jobs(), response.spec_hash());
  return 0;
}

static std::string StatusLine(const v1::SweepStatus& s, double elapsed) {
  const double fraction =
      s.jobs() > 0 ? (s.done() + s.failed() + s.cancelled() + s.running_progress()) / s.jobs()
                   : 1.0;
  const double eta = fraction > 0.01 ? elapsed * (1.0 - fraction) / fraction : 0.0;
  const int filled = static_cast<int>(fraction * 30);
  // "leased", as the jobs table says: a worker holds the job and runs it.
  return fmt::format(
      "sweep {} [{}{}] {}/{} done, {} failed, {} cancelled, {} leased, {} queued  {:.0f} s  ETA {}",
      s.sweep_id(), std::string(filled, '#'), std::string(30 - filled, '.'), s.done(), s.jobs(),
      s.failed(), s.cancelled(), s.leased(), s.queued(), elapsed,
      fraction > 0.01 && !s.finished() ? fmt::format("{:.0f} s", eta) : std::string("-"));
}

// Off a terminal, a line for each tenth of the jobs finished (done, failed or
// cancelled), and one whenever the number leased changes with none finished since the
// last line: workers taking their first jobs show at once, not when the first is done,
// and a long sweep's churn of leases adds only the changes just after each tenth's line.
class LogLines {
 public:
  bool Due(const v1::SweepStatus& s) {
    const int64_t finished = s.done() + s.failed() + s.cancelled();
    const int64_t tenth = std::max<int64_t>(1, s.jobs() / 10);
    const bool due = finished_ < 0 || finished / tenth != finished_ / tenth ||
                     (finished == finished_ && s.leased() != leased_) ||
                     (s.finished() && finished != finished_);
    if (due) {
      finished_ = finished;
      leased_ = s.leased();
    }
    return due;
  }

 private:
  int64_t finished_ = -1, leased_ = -1;
};

// Follows the sweep until it has finished; rides out a server restart.
int Watch(Client& client, int64_t sweep_id, const WatchOptions& c, v1::SweepStatus* last) {
  const bool tty = isatty(STDERR_FILENO) && !c.quiet;
  const auto start = std::chrono::steady_clock::now();
  auto elapsed = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  };
  double away_since = -1.0;
  LogLines lines;
  while (true) {
    v1::SweepRef ref;
    ref.set_sweep_id(sweep_id);
    // An hour per stream; a longer sweep is followed by opening a new one.
    auto context = client.Context(3600.0);
    std::unique_ptr<grpc::ClientReader<v1::SweepStatus>> reader =
        client.sweeps().WatchSweep(context.get(), ref);
    v1::SweepStatus status;
    bool got_any = false;
    while (reader->Read(&status)) {
      got_any = true;
      away_since = -1.0;
      *last = status;
      if (tty) {
        std::cerr << "\r" << StatusLine(status, elapsed()) << "   " << std::flush;
      } else if (!c.quiet && lines.Due(status)) {
        std::cerr << StatusLine(status, elapsed()) << "\n";
      }
    }
    grpc::Status s = reader->Finish();
    if (s.ok() && got_any && last->finished()) break;
    if (s.error_code() == grpc::StatusCode::DEADLINE_EXCEEDED) continue;  // the hour is up
    const bool transient = s.ok() || s.error_code() == grpc::StatusCode::UNAVAILABLE ||
                           s.error_code() == grpc::StatusCode::DEADLINE_EXCEEDED;
    if (!transient) {
      if (tty) std::cerr << "\n";
      return Fail("watch", s, client.server());
    }
    if (away_since < 0) {
      away_since = elapsed();
      if (!c.quiet) {
        std::cerr << (tty ? "\n" : "") << "watch: "
                  << UnreachableServer(client.server(),
                                       s.ok() ? "the stream ended early" : s.error_message())
                  << fmt::format("; retrying for up to {:.0f} s\n", c.reconnect_s);
      }
    }
    if (elapsed() - away_since > c.reconnect_s) {
      return Fail("watch",
                  grpc::Status(grpc::StatusCode::UNAVAILABLE,
                               fmt::format("away for {:.0f} s", c.reconnect_s)),
                  client.server());
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
  }
  if (tty) std::cerr << "\r" << StatusLine(*last, elapsed()) << "\n";
  for (const std::string& f : last->failures()) std::cerr << "failed: " << f << "\n";
  if (last->cancelled() > 0) {
    std::cerr << fmt::format(
        "watch: sweep {} was cancelled: {} done, {}{} cancelled\n", sweep_id, last->done(),
        last->failed() > 0 ? fmt::format("{} failed, ", last->failed()) : "", last->cancelled());
  }
  if (last->failed() > 0) return 1;
  if (last->cancelled() > 0) return 3;
  return 0;
}

}  // namespace crosscut
