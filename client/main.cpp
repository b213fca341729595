// crosscut: one binary, one subcommand per task.
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <iostream>
#include <regex>

#include "CLI/CLI.hpp"
#include "client/cli_parse.h"
#include "client/bench_command.h"
#include "client/format_option.h"
#include "client/progress_bar.h"
#include "client/scenario_commands.h"
#include "client/sweep_commands.h"
#include "client/calibrate_command.h"
#include "client/loop/loop_commands.h"
#include "client/report/report_command.h"
#include "client/table.h"
#include "dem/effects/effect.h"
#include "dem/model_spec.h"
#include "dem/scene/scene.h"
#include "dem/validation/validation.h"
#include "fmt/format.h"
#include "spdlog/sinks/stdout_color_sinks.h"
#include "spdlog/spdlog.h"

namespace {

using crosscut::Format;
using crosscut::AddFormatOption;
using crosscut::ProgressBar;
using crosscut::Table;

std::string SelfPath(const char* argv0) {
  std::error_code ec;
  const auto exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  return ec ? std::string(argv0) : exe.string();
}

int Validate(const std::string& filter, Format format) {
  Table table;
  table.columns = {"name", "expected", "measured", "tolerance", "unit", "pass"};
  int failures = 0;
  int cases = 0;
  for (const dem::ValidationCase& c : dem::ValidationCases()) {
    if (!filter.empty() && c.name.rfind(filter, 0) != 0) continue;
    ++cases;
    const auto start = std::chrono::steady_clock::now();
    spdlog::info("validate: {} ...", c.name);
    for (const dem::ValidationRecord& r : c.run()) {
      table.rows.push_back({r.name, r.expected, r.measured, r.tolerance, r.unit, r.pass});
      failures += !r.pass;
    }
    spdlog::info("validate: {} done in {:.1f} s", c.name,
                 std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  }
  if (cases == 0) {
    std::cerr << "validate: --filter=" << filter << " matches no case\n";
    return 2;
  }
  if (format == Format::kJson) {
    // Records with the fields of the issue: name, expected, measured, tolerance, pass.
    Table json;
    json.columns = {"name", "expected", "measured", "tolerance", "pass"};
    for (const auto& row : table.rows) json.rows.push_back({row[0], row[1], row[2], row[3], row[5]});
    json.Print(std::cout, format);
  } else {
    table.Print(std::cout, format);
  }
  if (format == Format::kTable) {
    std::cout << fmt::format("{} passed, {} failed\n", table.rows.size() - failures, failures);
  }
  return failures == 0 ? 0 : 1;
}

int Sim(const std::string& path, Format format) {
  absl::StatusOr<dem::Scene> scene = dem::LoadSceneFile(path);
  if (!scene.ok()) {
    std::cerr << scene.status().message() << "\n";
    return 2;
  }
  absl::StatusOr<dem::SceneSummary> summary;
  {
    ProgressBar bar("sim " + scene->name);
    summary = dem::RunScene(*scene, [&](double f) { bar.Update(f); });
  }
  if (!summary.ok()) {
    std::cerr << summary.status().message() << "\n";
    return 1;
  }
  const dem::SceneSummary& s = *summary;
  Table table;
  table.columns = {"quantity", "value", "unit"};
  table.rows = {
      {std::string("particles"), s.particles, std::string("-")},
      {std::string("steps"), s.steps, std::string("-")},
      {std::string("time_step"), s.time_step, std::string("s")},
      {std::string("simulated_time"), s.simulated_time, std::string("s")},
      {std::string("wall_time"), s.wall_seconds, std::string("s")},
      {std::string("neighbour_builds"), s.neighbour_builds, std::string("-")},
      {std::string("kinetic_energy"), s.final_energy.translational, std::string("J")},
      {std::string("rotational_energy"), s.final_energy.rotational, std::string("J")},
      {std::string("contacts_particle_particle"), s.final_contacts.particle_particle, std::string("-")},
      {std::string("contacts_particle_wall"), s.final_contacts.particle_wall, std::string("-")},
  };
  table.Print(std::cout, format);
  if (format == Format::kTable) {
    for (const std::string& f : s.files_written) std::cout << "wrote " << f << "\n";
  }
  return 0;
}

// The effects themselves: slot, law, what each reads and writes of the contact block,
// the material properties it declares and its validation case. docs/physics.md's effect
// table is this table in Markdown (scripts/physics-table.sh; a test keeps them equal).
Table EffectsTable() {
  Table table;
  table.columns = {"slot", "effect", "law", "reads", "writes", "material properties", "validation"};
  auto join = [](const std::vector<std::string>& names) {
    return names.empty() ? std::string("-") : dem::JoinNames(names);
  };
  for (const dem::EffectEntry& e : dem::EffectCatalogue()) {
    std::vector<std::string> reads, writes, properties;
    for (const dem::HandoffRead& r : e.info.reads) {
      reads.push_back(std::string(dem::HandoffName(r.what)) +
                      (r.only_when.empty() ? "" : " (" + r.only_when + ")"));
    }
    for (dem::Handoff w : e.info.writes) writes.push_back(dem::HandoffName(w));
    for (const dem::MaterialProperty& p : e.info.material_properties) {
      properties.push_back(p.name + " [" + p.unit + "]");
    }
    table.rows.push_back({std::string(dem::SlotName(e.info.slot)), e.info.name, e.info.summary,
                          join(reads), join(writes), join(properties), e.validation.name});
  }
  return table;
}

Table ParametersTable() {
  Table table;
  table.columns = {"effect", "slot", "parameter", "unit", "default", "min", "max", "role",
                   "diagnose", "description"};
  const std::string none = "-";
  for (const dem::EffectEntry& e : dem::EffectCatalogue()) {
    const std::string slot = dem::SlotName(e.info.slot);
    if (e.info.params.empty()) {
      table.rows.push_back({e.info.name, slot, none, none, none, none, none, none, none, e.info.summary});
    }
    for (const dem::ParamSpec& p : e.info.params) {
      const std::string def = p.required ? "required"
                              : !p.follows.empty() ? "= " + p.follows
                                                   : dem::FormatParamValue(p, p.default_value);
      crosscut::Cell lo = p.min, hi = p.max;
      // A choice has no range: its words stand in the min column, once.
      if (!p.choices.empty()) {
        lo = "one of " + dem::JoinNames(p.choices);
        hi = none;
      }
      const std::string diagnose =
          p.diagnose ? fmt::format("{:g} to {:g}", p.diagnose->lo, p.diagnose->hi) : none;
      table.rows.push_back({e.info.name, slot, p.name, p.unit, def, lo, hi,
                            p.role.empty() ? none : p.role, diagnose, p.description});
    }
  }
  return table;
}

int Effects(Format format) {
  if (format == Format::kMarkdown) {
    EffectsTable().Print(std::cout, format);
    std::cout << "\n";
  }
  ParametersTable().Print(std::cout, format);
  return 0;
}

}  // namespace

#ifdef CROSSCUT_WITH_EXAMPLE_EFFECTS
namespace dem {
std::vector<EffectEntry> ExampleEffects();  // examples/effects/catalogue.cpp
}
#endif

int main(int argc, char** argv) {
#ifdef CROSSCUT_WITH_EXAMPLE_EFFECTS
  // crosscut-with-examples: a build of crosscut with effects of its own, which join the
  // catalogue before anything reads a model (as the example effects' test binary does).
  if (absl::Status s = dem::AddEffects(dem::ExampleEffects()); !s.ok()) {
    std::cerr << "crosscut: " << s << "\n";
    return 2;
  }
#endif
  CLI::App app{"crosscut: does a cross-stream sample cutter take a fair sample? DEM answers."};
  app.require_subcommand(1);
  std::string log_level = "info";
  app.add_option("--log-level", log_level, "trace, debug, info, warn, error")->default_str("info");

  Format validate_format = Format::kTable;
  std::string validate_filter;
  CLI::App* validate = app.add_subcommand("validate", "run the analytic validation cases of the contact laws");
  validate->add_option("--filter", validate_filter, "run only cases whose name starts with this (e.g. restitution_)");
  AddFormatOption(validate, &validate_format);

  Format effects_format = Format::kTable;
  CLI::App* effects = app.add_subcommand("effects", "list the catalogue of physical effects and their parameters");
  AddFormatOption(effects, &effects_format);

  std::string model_text;
  bool model_given_only = false;
  CLI::App* model = app.add_subcommand(
      "model", "check a model spec and print it in canonical form; save, list, show versions");
  model->add_option("spec", model_text,
                    "a named model (paper, paper-solution-1, -2, -3) or a spec, e.g. "
                    "\"normal=hysteretic_linear(restitution=0.3) body=gravity\"");
  model->add_flag("--given", model_given_only,
                  "print only the parameters the spec gives (default: every parameter, its "
                  "default written out, as a saved model version keeps it)");

  std::string scene_path;
  Format sim_format = Format::kTable;
  CLI::App* sim = app.add_subcommand("sim", "run a scenario (cutter, lab tests) or a scene file");
  sim->require_subcommand(1);
  CLI::App* sim_scene = sim->add_subcommand("scene", "run a scene file (docs/scene-format.md)");
  sim_scene->add_option("scene", scene_path, "scene YAML file")->required()->check(CLI::ExistingFile);
  AddFormatOption(sim_scene, &sim_format);
  crosscut::CutterCommand cutter_command;
  CLI::App* sim_cutter = sim->add_subcommand(
      "cutter", "belt-fed cross-stream cutter: extraction by size group and grade bias (docs/cutter.md)");
  crosscut::AddCutterOptions(sim_cutter, cutter_command);
  // One command object per lab test: each declares its own apparatus options.
  crosscut::LabTestCommand lab_commands[3];
  std::vector<CLI::App*> sim_lab;
  const std::pair<dem::scenario::LabTest, const char*> lab_tests[] = {
      {dem::scenario::LabTest::kLiftingCylinder,
       "lifting cylinder: the repose angle of the heap (docs/lab-tests.md)"},
      {dem::scenario::LabTest::kShearBox,
       "shear box: the slope left when its flap opens, as internal friction angle"},
      {dem::scenario::LabTest::kDrawDown,
       "draw-down: the upper box's slopes and the lower box's heap"}};
  for (int k = 0; k < 3; ++k) {
    lab_commands[k].params.test = lab_tests[k].first;
    sim_lab.push_back(
        sim->add_subcommand(dem::scenario::LabTestName(lab_tests[k].first), lab_tests[k].second));
    crosscut::AddLabTestOptions(sim_lab.back(), lab_commands[k]);
  }

  crosscut::BenchOptions bench_options;
  CLI::App* bench = app.add_subcommand("bench", "time the benchmark problem against LIGGGHTS (interleaved runs)");
  CLI::App* bench_child = app.add_subcommand("bench-child", "one timed run (used by bench)");
  bench_child->group("");
  for (CLI::App* b : {bench, bench_child}) {
    b->add_option("--problem", bench_options.problem,
                  "20k or 80k (against LIGGGHTS), or cutter-smoke (one smoke cutter run per --runs)")
        ->check(CLI::IsMember({"20k", "80k", "cutter-smoke"}));
    b->add_option("--threads", bench_options.threads, "TBB threads (LIGGGHTS: MPI ranks)")->check(CLI::Range(1, 256));
    b->add_option("--model", bench_options.model, "bench (LIGGGHTS' Hooke law) or paper (hysteretic_linear)")
        ->check(CLI::IsMember({"bench", "paper"}));
    b->add_option("--settle-steps", bench_options.settle_steps, "untimed steps first")->check(CLI::Range(0, 100000000));
    b->add_option("--timed-steps", bench_options.timed_steps, "timed steps")->check(CLI::Range(1, 100000000));
  }
  bench->add_option("--runs", bench_options.runs, "interleaved runs per engine")->check(CLI::Range(1, 100));
  bench->add_option("--liggghts", bench_options.liggghts, "auto (run it where installed) or off")
      ->check(CLI::IsMember({"auto", "off"}));
  AddFormatOption(bench, &bench_options.format);

  crosscut::SweepCommands sweep_commands;
  crosscut::AddSweepCommands(app, sweep_commands);
  crosscut::CalibrateCommands calibrate_commands;
  crosscut::AddCalibrateCommands(app, calibrate_commands);
  crosscut::LoopCommands loop_commands;
  crosscut::AddLoopCommands(app, model, loop_commands);
  crosscut::ReportCommand report_command;
  crosscut::AddReportCommand(app, report_command);

  if (std::optional<int> rc = crosscut::ParseCommandLine(app, "crosscut", argc, argv)) return *rc;
  // Logs and progress go to stderr: stdout carries only the tables (or the CSV / JSON).
  spdlog::set_default_logger(spdlog::stderr_color_mt("crosscut"));
  spdlog::set_level(spdlog::level::from_str(log_level));
  spdlog::set_pattern("[%H:%M:%S.%e] [%^%l%$] %v");

  if (validate->parsed()) return Validate(validate_filter, validate_format);
  if (effects->parsed()) return Effects(effects_format);
  if (int rc = crosscut::RunLoopCommand(loop_commands); rc >= 0) return rc;
  if (int rc = crosscut::RunReportCommand(report_command); rc >= 0) return rc;
  if (model->parsed()) {
    if (model_text.empty()) {
      std::cerr << "model: give a spec to check, or save, list or show (crosscut model --help)\n";
      return 2;
    }
    absl::StatusOr<dem::ModelSpec> spec = dem::scenario::ParseModelOrName(model_text);
    if (!spec.ok()) {
      std::cerr << spec.status().message() << "\n";
      return 2;
    }
    std::cout << (model_given_only ? *spec : dem::WithEveryParameter(*spec)).ToString() << "\n";
    return 0;
  }
  if (sim_scene->parsed()) return Sim(scene_path, sim_format);
  if (sim_cutter->parsed()) return crosscut::RunCutterCommand(cutter_command);
  for (int k = 0; k < 3; ++k) {
    if (sim_lab[k]->parsed()) return crosscut::RunLabTestCommand(lab_commands[k]);
  }
  if (bench->parsed()) return crosscut::RunBench(bench_options, SelfPath(argv[0]));
  if (bench_child->parsed()) return crosscut::RunBenchChild(bench_options);
  if (int rc = crosscut::RunSweepCommand(sweep_commands); rc >= 0) return rc;
  if (int rc = crosscut::RunCalibrateCommand(calibrate_commands); rc >= 0) return rc;
  return 0;
}
