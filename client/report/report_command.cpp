#include "client/report/report_command.h"

#include <chrono>
#include <ctime>
#include <iostream>

#include "client/report/sweep_report.h"
#include "client/write_file.h"
#include "fmt/chrono.h"
#include "fmt/format.h"
#include "spdlog/spdlog.h"

namespace crosscut {
namespace {

absl::Status FromGrpc(const std::string& what, const grpc::Status& s) {
  return absl::UnavailableError(fmt::format("report: {}: {}", what, s.error_message()));
}

absl::StatusOr<report::SweepData> FetchSweep(Client& client, int64_t sweep_id) {
  report::SweepData data;
  v1::SweepRef ref;
  ref.set_sweep_id(sweep_id);
  if (grpc::Status s = client.sweeps().GetSweep(client.Context().get(), ref, &data.status); !s.ok()) {
    if (s.error_code() == grpc::StatusCode::NOT_FOUND)
      return absl::NotFoundError(fmt::format("report: sweep={} must be a sweep of {} ({})", sweep_id,
                                             client.server(), s.error_message()));
    return FromGrpc("the sweep", s);
  }
  if (grpc::Status s = client.sweeps().ListJobs(client.Context().get(), ref, &data.jobs); !s.ok())
    return FromGrpc("its jobs", s);
  if (data.status.scenario().find("cutter") != std::string::npos) {
    if (grpc::Status s = client.sweeps().GetExtraction(client.Context().get(), ref, &data.extraction); !s.ok())
      return FromGrpc("its extraction table", s);
    if (grpc::Status s = client.sweeps().GetBias(client.Context().get(), ref, &data.bias); !s.ok())
      return FromGrpc("its bias table", s);
    if (grpc::Status s = client.sweeps().GetDelimitation(client.Context().get(), ref, &data.delimitation); !s.ok())
      return FromGrpc("its delimitation table", s);
  }
  data.generated_at = fmt::format("{:%Y-%m-%dT%H:%M:%SZ}", fmt::gmtime(std::time(nullptr)));
  return data;
}

}  // namespace

absl::Status WriteSweepReport(Client& client, int64_t sweep_id, const std::string& path) {
  absl::StatusOr<report::SweepData> data = FetchSweep(client, sweep_id);
  if (!data.ok()) return data.status();
  const bool cutter = data->status.scenario().find("cutter") != std::string::npos;
  const std::string html = cutter ? report::CutterSweepHtml(*data) : report::ObservablesSweepHtml(*data);
  return WriteFileWhole(path, html, "report: --out");
}

void AddReportCommand(CLI::App& app, ReportCommand& c) {
  c.app = app.add_subcommand("report", "a sweep's figures and tables as one self-contained HTML page");
  c.app->add_option("sweep", c.sweep_id, "sweep id")->required()->check(CLI::PositiveNumber);
  c.app->add_option("--out", c.out_path, "the HTML file to write")->required();
  AddSessionOptions(c.app, &c.session);
}

int RunReportCommand(const ReportCommand& c) {
  if (c.app == nullptr || !c.app->parsed()) return -1;
  if (!c.session.remote && spdlog::get_level() == spdlog::level::info) spdlog::set_level(spdlog::level::warn);
  SessionOptions options = c.session;
  options.holder = "crosscut report";
  absl::StatusOr<std::unique_ptr<ServiceSession>> session = ServiceSession::Open(options);
  if (!session.ok()) {
    std::cerr << "report: " << session.status().message() << "\n";
    return 1;
  }
  const auto start = std::chrono::steady_clock::now();
  if (absl::Status s = WriteSweepReport((*session)->client(), c.sweep_id, c.out_path); !s.ok()) {
    std::cerr << s.message() << "\n";
    return 1;
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::cerr << fmt::format("report: sweep {} of {} written to {} in {:.2f} s\n", c.sweep_id,
                           (*session)->where(), c.out_path, seconds);
  return 0;
}

}  // namespace crosscut
