#include "client/report/report_command.h"

#include <chrono>
#include <ctime>
#include <iostream>

#include "client/report/loop_report.h"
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

std::string Now();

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
  data.generated_at = Now();
  return data;
}

std::string Now() { return fmt::format("{:%Y-%m-%dT%H:%M:%SZ}", fmt::gmtime(std::time(nullptr))); }

absl::StatusOr<std::string> ComparisonPage(Client& client, int64_t id) {
  v1::ComparisonRef ref;
  ref.set_id(id);
  v1::Comparison comparison;
  if (grpc::Status s = client.loop().GetComparison(client.Context().get(), ref, &comparison); !s.ok()) {
    if (s.error_code() == grpc::StatusCode::NOT_FOUND)
      return absl::NotFoundError(fmt::format("report: --compare={} must be a comparison of {} (crosscut history lists them)", id, client.server()));
    return FromGrpc("the comparison", s);
  }
  return report::ComparisonHtml(comparison, Now());
}

absl::StatusOr<std::string> HistoryPage(Client& client, const std::string& set) {
  v1::ListComparisonsRequest request;
  request.set_measurement_set(set);
  v1::ComparisonList list;
  if (grpc::Status s = client.loop().ListComparisons(client.Context().get(), request, &list); !s.ok())
    return FromGrpc("the comparisons", s);
  if (list.comparisons_size() == 0) {
    return absl::NotFoundError(set.empty() ? "report: --history: no comparison is stored yet (crosscut compare makes one)"
                                           : fmt::format("report: --history: no comparison against --measurements={} is stored", set));
  }
  return report::HistoryHtml(list, set, Now());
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
  c.app = app.add_subcommand(
      "report", "a sweep's, a comparison's or the history's figures as one self-contained HTML page");
  CLI::Option* sweep = c.app->add_option("sweep", c.sweep_id, "sweep id")->check(CLI::PositiveNumber);
  CLI::Option* compare = c.app->add_option("--compare", c.comparison_id, "a comparison's page (its id: crosscut history)")
                             ->check(CLI::PositiveNumber)
                             ->excludes(sweep);
  CLI::Option* history = c.app->add_flag("--history", c.history, "chi^2/dof per model version: the error falling")
                             ->excludes(sweep)
                             ->excludes(compare);
  c.app->add_option("--measurements", c.measurements, "--history against this set only")->needs(history);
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
  if (c.sweep_id == 0 && c.comparison_id == 0 && !c.history) {
    std::cerr << "report: give a sweep id, --compare ID or --history (crosscut report --help)\n";
    return 2;
  }
  const auto start = std::chrono::steady_clock::now();
  Client& client = (*session)->client();
  absl::Status written;
  std::string what;
  if (c.sweep_id > 0) {
    written = WriteSweepReport(client, c.sweep_id, c.out_path);
    what = fmt::format("sweep {}", c.sweep_id);
  } else {
    absl::StatusOr<std::string> page =
        c.history ? HistoryPage(client, c.measurements) : ComparisonPage(client, c.comparison_id);
    written = page.ok() ? WriteFileWhole(c.out_path, *page, "report: --out") : page.status();
    what = c.history ? "the history" : fmt::format("comparison {}", c.comparison_id);
  }
  if (!written.ok()) {
    std::cerr << written.message() << "\n";
    return 1;
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::cerr << fmt::format("report: {} of {} written to {} in {:.2f} s\n", what, (*session)->where(),
                           c.out_path, seconds);
  return 0;
}

}  // namespace crosscut
