#pragma once
// The sweep service from the command line: submit, watch, status, cancel, table,
// export, and `run`, which embeds a server and workers on loopback for one sweep.
#include <string>

#include "CLI/CLI.hpp"
#include "client/table.h"

namespace crosscut {

struct SweepCommands {
  // Where the server is and how to talk to it.
  std::string server = "127.0.0.1:50051";
  std::string token_file, tls_ca;
  double deadline_s = 30.0;
  // submit / run
  std::string spec_path, preset, scale = "smoke";
  int replicates = 3;
  // watch, cancel, table, export
  int64_t sweep_id = 0;
  std::string table_kind;
  std::string csv_directory;
  double reconnect_s = 300.0;
  bool quiet = false;
  bool observables = false;  // scenarios --observables
  // run
  std::string db_path = "crosscut-run.db";
  std::string report_path;  // run: the HTML report (empty: report.html beside the DB)
  int jobs = 0;  // 0 = one per core
  int threads = 1;
  Format format = Format::kTable;

  CLI::App *submit = nullptr, *watch = nullptr, *status = nullptr, *cancel = nullptr,
           *table = nullptr, *exporter = nullptr, *run = nullptr, *scenarios = nullptr;
};

void AddSweepCommands(CLI::App& app, SweepCommands& commands);
// The exit code of whichever sweep command was parsed, or -1 if none was.
int RunSweepCommand(SweepCommands& commands);

}  // namespace crosscut
