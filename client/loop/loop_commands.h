#pragma once
// The model-vs-measurement loop from the command line (docs/measurements.md):
// `measurements import|list|show|export`, `model save|list|show`, `compare`, `history`
// `synth`, `diagnose`, `fit` and the blind trials of `identifiability`. Each reads and writes the results DB through a ServiceSession: --db FILE
// (served here, the default) or --server ADDR.
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "CLI/CLI.hpp"
#include "client/service_session.h"
#include "client/table.h"

namespace crosscut {

struct LoopCommands {
  SessionOptions session;
  Format format = Format::kTable;
  bool quiet = false;
  // measurements
  std::string file, set_name, out_path;
  // model save / show
  std::string version, spec, parent, note;
  bool has_parent = false;
  // compare
  std::string model, measurements, scale = "smoke";
  int replicates = 3;
  // synth
  std::string truth, noise;
  std::vector<std::string> conditions;  // synth, identifiability: one or more CSV files
  double noise_default = std::numeric_limits<double>::quiet_NaN();
  int64_t seed = 0;
  int repeats = 3;
  // diagnose, fit
  std::vector<std::string> only_candidates, exclude_candidates;
  std::string add_effect, save_as;
  std::string report_path;  // diagnose --report: its HTML page
  std::vector<std::string> retune;
  // identifiability (also spec: the base model; conditions, noise, seed, out_path)
  int trials = 10;
  std::vector<double> levels;  // knob coordinates of a designed set of truths

  CLI::App *import = nullptr, *list_sets = nullptr, *show_set = nullptr, *export_set = nullptr;
  CLI::App *save_model = nullptr, *list_models = nullptr, *show_model = nullptr;
  CLI::App *compare = nullptr, *history = nullptr, *synth = nullptr, *diagnose = nullptr;
  CLI::App *fit = nullptr, *identifiability = nullptr;
};

// `model` is the existing `crosscut model` command, which gains save, list and show.
void AddLoopCommands(CLI::App& app, CLI::App* model, LoopCommands& commands);
// The exit code of whichever loop command was parsed, or -1 if none was.
int RunLoopCommand(LoopCommands& commands);

// The first seed of synth's truth runs for --seed N: far from compare's (1, 2, ...), so a
// truth and a model with the same spec never share a run.
int64_t SynthFirstSeed(int64_t seed);

}  // namespace crosscut
