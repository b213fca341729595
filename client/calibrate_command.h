#pragma once
// `crosscut calibrate plan|fit|optimize|verify`: the paper's calibration (its section
// 4.2) as one workflow over the sweep service: a design over the contact parameters run
// in the three lab tests, a regression per response, the composite desirability
// maximised over the box, and the best solutions simulated against the targets.
#include <string>

#include "CLI/CLI.hpp"
#include "client/service_client.h"
#include "client/table.h"

namespace crosscut {

struct CalibrateCommands {
  Connection connection;
  // plan
  std::string factors =
      "rolling_friction=0.1:0.9,sliding_friction=0.1:0.9,attractive_force=0.5:1.0";
  std::string design = "full";
  int fraction = 1, centre_points = 0, samples = 10, replicates = 2;
  std::string tests = "lifting_cylinder,shear_box,draw_down";
  std::string responses;  // test.observable,...; empty = every angle the tests measure
  std::string scale = "smoke";
  uint64_t seed = 1;
  std::string ore_path;  // plan and verify: the ore file the lab tests fill with
  bool print_only = false;
  // fit
  int64_t sweep_id = 0;
  std::string model_form;  // fit's model, and plan's check of its design; empty = every interaction
  std::string goals_path;  // goals (Table 5) from an equations file; default the paper's
  std::string write_path;  // write the fitted equations with the goals, for optimize
  // optimize / verify
  std::string equations_path;
  int solutions = 3, grid = 41;
  std::string report_path;  // optimize --report: the calibration's HTML page
  Format format = Format::kTable;

  CLI::App *plan = nullptr, *fit = nullptr, *optimize = nullptr, *verify = nullptr;
};

void AddCalibrateCommands(CLI::App& app, CalibrateCommands& commands);
// The plan's sweep spec (YAML), checked whole: factor ranges and names, tests, responses,
// and that the design can estimate the model. Errors name the option and the value.
absl::StatusOr<std::string> PlanYaml(const CalibrateCommands& commands);
// The exit code of the calibrate command parsed, or -1 if none was.
int RunCalibrateCommand(CalibrateCommands& commands);

}  // namespace crosscut
