// `crosscut identifiability`: blind trials of diagnose and fit. Each trial draws a hidden
// effect of the base model's candidates at a random strength, or none (a decoy), and
// synthesises measurements from that truth in a results DB of its own; diagnose and fit
// then work in another DB that holds the base model and the measurements only. The truth
// never reaches them: not in a file, an argument, a seed or a name.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <map>
#include <random>

#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "client/analysis/statistics.h"
#include "client/loop/loop_internal.h"
#include "client/loop/measurement_file.h"
#include "client/summary_stats.h"
#include "client/table.h"
#include "fmt/format.h"
#include "server/convert_loop.h"

namespace crosscut::loop_detail {
namespace {

using dem::scenario::Measurement;

constexpr const char* kNone = "none";

struct Trial {
  std::string truth = kNone;  // the hidden effect, or none
  double strength = std::nan("");
  bool weak = false;          // drawn, but too weak to move the measurements beyond noise
  std::string verdict, named = kNone;
  std::string held_out_verdict, held_out_named;  // diagnose again without the truth's effect
  double fitted = std::nan(""), chi2_before = std::nan(""), chi2_after = std::nan("");
  double seconds = 0.0;
  std::string expected() const { return weak ? std::string(kNone) : truth; }
};

// chi^2 of `a` against `b` over the rows, in units of each row's noise.
double Chi2Between(const std::vector<Measurement>& a, const std::vector<Measurement>& b,
                   const std::vector<double>& noise) {
  double chi2 = 0.0;
  for (size_t i = 0; i < a.size() && i < b.size(); ++i)
    chi2 += std::pow((a[i].value - b[i].value) / noise[i], 2);
  return chi2;
}

absl::Status Import(ServiceSession& session, const std::string& name,
                    const std::vector<Measurement>& rows) {
  v1::MeasurementSet set;
  set.set_name(name);
  set.set_source_file(name + ".csv");
  for (const Measurement& m : rows) *set.add_rows() = ToMeasurementProto(m);
  v1::MeasurementSet stored;
  Client& client = session.client();
  grpc::Status s = client.loop().ImportMeasurements(client.Context().get(), set, &stored);
  return s.ok() ? absl::OkStatus() : absl::InternalError(s.error_message());
}

// The model side of one trial: diagnose, and fit when an effect is named.
absl::Status Blind(ServiceSession& model_db, const LoopCommands& c, int t, Trial& trial, int* rc) {
  LoopCommands d = c;
  d.model = "base";
  d.measurements = absl::StrFormat("trial-%d", t);
  d.quiet = true;
  d.only_candidates.clear();
  d.exclude_candidates.clear();
  absl::StatusOr<DiagnoseResult> r = DiagnoseInSession(model_db, d, rc);
  if (!r.ok()) return r.status();
  const Diagnosis& dx = r->diagnosis;
  trial.verdict = VerdictName(dx.verdict);
  trial.chi2_before = dx.dof_before > 0 ? dx.chi2_before / dx.dof_before : std::nan("");
  // Held out: the same set with the hidden effect left out of the candidates must not
  // be pinned on another. Only the candidate list changes; the truth's strength and spec
  // stay on the truths' side.
  if (trial.expected() != kNone) {
    LoopCommands h = d;
    h.exclude_candidates = {trial.truth};
    absl::StatusOr<DiagnoseResult> held = DiagnoseInSession(model_db, h, rc);
    if (!held.ok()) return held.status();
    trial.held_out_verdict = VerdictName(held->diagnosis.verdict);
    trial.held_out_named = held->diagnosis.verdict == Verdict::kEffect
                               ? held->diagnosis.candidates.front().name
                               : std::string(kNone);
  }
  if (dx.verdict != Verdict::kEffect) return absl::OkStatus();
  const CandidateFit& best = dx.candidates.front();
  trial.named = best.name;
  d.add_effect = best.name;
  d.save_as = absl::StrFormat("trial-%d-fit", t);
  absl::StatusOr<FitResult> fit = FitInSession(model_db, d, rc);
  if (!fit.ok()) return fit.status();
  trial.fitted = fit->strength;
  trial.chi2_after = fit->comparison.report.chi2_per_dof();
  return absl::OkStatus();
}

void PrintTrials(const LoopCommands& c, const std::vector<Trial>& trials,
                 const std::vector<std::string>& effects, double seconds) {
  int decoys = 0, weak = 0, alarms = 0, hidden = 0, named = 0, held = 0, held_named = 0;
  std::vector<double> errors;
  std::map<std::string, std::map<std::string, int>> confusion;
  for (const Trial& t : trials) {
    confusion[t.expected()][t.named]++;
    if (t.weak) ++weak;
    if (t.expected() == kNone) {
      ++decoys;
      if (t.named != kNone) ++alarms;
      continue;
    }
    ++hidden;
    ++held;
    if (t.held_out_named != kNone) ++held_named;
    if (t.named == t.truth) {
      ++named;
      errors.push_back(std::abs(t.fitted - t.strength) / t.strength);
    }
  }
  std::sort(errors.begin(), errors.end());
  const double median_error = errors.empty() ? std::nan("") : errors[errors.size() / 2];
  if (c.format == Format::kJson) {
    std::cout << fmt::format(
        "{{\"trials\": {}, \"hidden\": {}, \"identified\": {}, \"identification_rate\": {}, "
        "\"decoys\": {}, \"weak_draws\": {}, \"false_alarms\": {}, \"false_alarm_rate\": {}, "
        "\"median_strength_error\": {}, \"held_out\": {}, \"held_out_named\": {}, "
        "\"wall_seconds\": {}}}\n",
        trials.size(), hidden, named, JsonNumber(hidden ? double(named) / hidden : std::nan("")),
        decoys, weak, alarms, JsonNumber(decoys ? double(alarms) / decoys : std::nan("")),
        JsonNumber(median_error), held, held_named, JsonNumber(seconds));
    return;
  }
  Table t;
  t.columns = {"trial", "truth", "strength", "weak", "verdict", "named", "fitted",
               "chi2/dof before", "after", "held out", "s"};
  for (size_t k = 0; k < trials.size(); ++k) {
    const Trial& x = trials[k];
    t.rows.push_back({static_cast<int64_t>(k + 1), x.truth, FormatFigure(x.strength),
                      std::string(x.weak ? "weak" : ""), x.verdict, x.named,
                      FormatFigure(x.fitted), FormatFigure(x.chi2_before),
                      FormatFigure(x.chi2_after),
                      x.held_out_verdict.empty() ? std::string("-")
                                                 : x.held_out_verdict + " " + x.held_out_named,
                      FormatFigure(x.seconds)});
  }
  t.Print(std::cout, Format::kTable);
  std::vector<std::string> columns = effects;
  columns.push_back(kNone);
  Table m;
  m.columns = {"truth \\ named"};
  for (const std::string& e : columns) m.columns.push_back(e);
  for (const std::string& truth : columns) {
    std::vector<Cell> row = {truth};
    for (const std::string& e : columns) row.push_back(static_cast<int64_t>(confusion[truth][e]));
    m.rows.push_back(row);
  }
  std::cout << "\nConfusion (a weak draw counts as none):\n";
  m.Print(std::cout, Format::kTable);
  std::cout << fmt::format(
      "\nidentified {} of {} hidden effects ({}); false alarms {} of {} decoys ({}), {} of them "
      "weak draws; median strength error of the identified {}; with the hidden effect held "
      "out, another was named in {} of {}; {} s\n",
      named, hidden, hidden ? fmt::format("{:.0f} %", 100.0 * named / hidden) : "-", alarms,
      decoys, decoys ? fmt::format("{:.0f} %", 100.0 * alarms / decoys) : "-", weak,
      std::isfinite(median_error) ? fmt::format("{:.1f} %", 100.0 * median_error) : "-",
      held_named, held, FormatFigure(seconds));
}

// The trials' truths, as (index into the effects, or `count` for none; knob coordinate):
// with --levels, each effect at each level in turn (a design, no decoys); otherwise drawn
// from the seed, a decoy being as likely as each effect.
std::vector<std::pair<size_t, double>> PlanTrials(const LoopCommands& c, size_t count,
                                                  std::mt19937_64& rng) {
  std::vector<std::pair<size_t, double>> plan;
  if (!c.levels.empty()) {
    for (size_t e = 0; e < count; ++e) {
      for (const double level : c.levels) plan.emplace_back(e, level);
    }
    return plan;
  }
  for (int t = 1; t <= c.trials; ++t) {
    const size_t pick = std::uniform_int_distribution<size_t>(0, count)(rng);
    const double x = std::uniform_real_distribution<double>(-0.8, 0.8)(rng);
    plan.emplace_back(pick, x);
  }
  return plan;
}

}  // namespace

int RunIdentifiability(const LoopCommands& c) {
  absl::StatusOr<std::vector<Measurement>> rows = ReadConditionsFiles(c.conditions);
  if (!rows.ok()) return FailWith("identifiability: --conditions", rows.status());
  absl::StatusOr<std::vector<double>> noise = NoiseSds(c, *rows);
  if (!noise.ok()) return FailWith("identifiability", noise.status());
  absl::StatusOr<dem::ModelSpec> base = dem::scenario::ParseModelOrName(c.spec);
  if (!base.ok()) return FailWith("identifiability: --base", base.status());
  absl::StatusOr<std::vector<Candidate>> effects =
      SelectCandidates(ListCandidates(*base), c.only_candidates, {});
  if (!effects.ok()) return FailWith("identifiability: --effects", effects.status());
  std::vector<std::string> names;
  for (const Candidate& e : *effects) names.push_back(e.name);
  // Two results DBs: the truths' and the blind one.
  LoopCommands truth_side = c, model_side = c;
  truth_side.session.db_path = c.out_path + "/truths.db";
  model_side.session.db_path = c.out_path + "/blind.db";
  std::error_code ec;
  std::filesystem::create_directories(c.out_path, ec);
  std::unique_ptr<ServiceSession> truths = OpenSession(truth_side, "identifiability");
  std::unique_ptr<ServiceSession> blind = OpenSession(model_side, "identifiability");
  if (!truths || !blind) return 1;
  {
    v1::ModelVersion version, saved;
    version.set_name("base");
    version.set_spec(c.spec);
    version.set_note("identifiability: the base model");
    Client& client = blind->client();
    if (grpc::Status s = client.loop().SaveModelVersion(client.Context().get(), version, &saved);
        !s.ok() && s.error_code() != grpc::StatusCode::ALREADY_EXISTS) {
      return Fail("identifiability: saving the base", s, client.server());
    }
  }
  std::mt19937_64 rng(static_cast<uint64_t>(c.seed));
  std::vector<Trial> trials;
  const auto started = std::chrono::steady_clock::now();
  int rc = 0;
  LoopCommands synth = c;
  synth.quiet = true;
  std::vector<double> no_noise(rows->size(), 0.0);
  synth.truth = c.spec;
  synth.seed = c.seed;
  absl::StatusOr<std::vector<Measurement>> base_values =
      SynthesizeInSession(*truths, synth, *rows, no_noise, &rc);
  if (!base_values.ok()) return rc != 0 ? rc : 1;
  const double weak_line = analysis::ChiSquaredQuantile(0.95, static_cast<double>(rows->size()));
  const std::vector<std::pair<size_t, double>> plan = PlanTrials(c, effects->size(), rng);
  for (int t = 1; t <= static_cast<int>(plan.size()); ++t) {
    const auto trial_start = std::chrono::steady_clock::now();
    Trial trial;
    const auto [pick, x] = plan[t - 1];
    synth.truth = c.spec;
    if (pick < effects->size()) {
      const Candidate& e = (*effects)[pick];
      trial.truth = e.name;
      trial.strength = KnobStrength(e, x);
      absl::StatusOr<std::string> spec = ModelWithCandidate(*base, e, trial.strength);
      if (!spec.ok()) return FailWith("identifiability", spec.status());
      synth.truth = *spec;
    }
    synth.seed = c.seed * 1000 + t;
    absl::StatusOr<std::vector<Measurement>> measured =
        SynthesizeInSession(*truths, synth, *rows, *noise, &rc);
    if (!measured.ok()) return rc != 0 ? rc : 1;
    absl::StatusOr<std::vector<Measurement>> exact =
        SynthesizeInSession(*truths, synth, *rows, no_noise, &rc);
    if (!exact.ok()) return rc != 0 ? rc : 1;
    trial.weak = trial.truth != kNone && Chi2Between(*exact, *base_values, *noise) < weak_line;
    if (absl::Status s = Import(*blind, absl::StrFormat("trial-%d", t), *measured); !s.ok())
      return FailWith("identifiability: importing a trial's set", s);
    if (absl::Status s = Blind(*blind, c, t, trial, &rc); !s.ok()) return rc != 0 ? rc : 1;
    trial.seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - trial_start).count();
    std::cerr << fmt::format("identifiability: trial {}/{}: truth {}{}, {} {}\n", t, plan.size(),
                             trial.truth, trial.weak ? " (weak)" : "", trial.verdict, trial.named);
    trials.push_back(trial);
  }
  PrintTrials(c, trials, names,
              std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count());
  return 0;
}

}  // namespace crosscut::loop_detail
