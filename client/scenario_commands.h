#pragma once
// `crosscut sim cutter|lifting_cylinder|shear_box|draw_down`: typed options for each
// scenario, a progress bar, and the results as a table, CSV or JSON.
#include "CLI/CLI.hpp"
#include "client/table.h"
#include "dem/scenarios/cutter.h"
#include "dem/scenarios/lab_tests.h"

namespace crosscut {

struct CutterCommand {
  dem::scenario::CutterParams params;
  std::string scale = "smoke";  // a first look in seconds; standard and paper are slower
  int replicates = 1;  // seeds seed, seed + 1, ...: mean and spread per group
  Format format = Format::kTable;
  // --until-se PCT --until-se-of ESTIMATOR: the stopping rule, set on params when run.
  double until_se_pct = 0.0;
  std::string until_se_of = "fse_free";  // fse_free, eq1 or both
};
// Declares the options of `sim cutter` on `app`.
void AddCutterOptions(CLI::App* app, CutterCommand& command);
void AddOreOptions(CLI::App* app, dem::scenario::OreModel& ore);
// --seed, checked to [1, 2^40] as a sweep spec's seeds.
void AddSeedOption(CLI::App* app, uint64_t* seed, const std::string& help);
// --vtk, --vtk-interval, --vtk-format, the ore and model options and --format, shared by
// every scenario.
void AddScenarioOutputOptions(CLI::App* app, std::string& vtk_directory, double& vtk_interval_s,
                              dem::VtkFormat& vtk_format, dem::scenario::OreModel& ore,
                              Format* format);
int RunCutterCommand(CutterCommand& command);

struct LabTestCommand {
  dem::scenario::LabTestParams params;
  std::string scale = "smoke";  // a first look in seconds; standard and paper are slower
  int replicates = 1;  // seeds seed, seed + 1, ...: mean and spread of each angle
  Format format = Format::kTable;
};
// Declares the options of `sim lifting_cylinder|shear_box|draw_down` (lab_test_command.cpp).
void AddLabTestOptions(CLI::App* app, LabTestCommand& command);
int RunLabTestCommand(LabTestCommand& command);

}  // namespace crosscut
