#pragma once
// `crosscut report SWEEP_ID --out FILE.html`, `crosscut report --compare ID`, `crosscut
// report --history [--measurements SET]`: one self-contained HTML page of a sweep's, a
// comparison's or the history's figures and tables (docs/report.md), from --db FILE or
// --server ADDR.
#include <cstdint>
#include <string>

#include "CLI/CLI.hpp"
#include "absl/status/status.h"
#include "client/service_session.h"

namespace crosscut {

struct ReportCommand {
  CLI::App* app = nullptr;
  SessionOptions session;
  int64_t sweep_id = 0;       // a sweep's page
  int64_t comparison_id = 0;  // --compare: a comparison's page
  bool history = false;       // --history: chi^2/dof per model version
  std::string measurements;   // --history narrowed to one set
  std::string out_path;
};

void AddReportCommand(CLI::App& app, ReportCommand& c);
// -1 when the report command was not given; else its exit code.
int RunReportCommand(const ReportCommand& c);

// Fetches a sweep's status, tables and jobs and writes its report whole to `path`; what
// `crosscut run` calls for its sweep. The cutter's page for a cutter sweep, the
// observables' page otherwise.
absl::Status WriteSweepReport(Client& client, int64_t sweep_id, const std::string& path);

}  // namespace crosscut
