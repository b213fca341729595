// `crosscut compare`, `history` and `synth`: the runs behind a comparison or a synthetic
// set, submitted as one sweep and waited for; the figures from client/loop/compare.h.
#include <cmath>
#include <iostream>
#include <map>
#include <random>
#include <sstream>

#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "client/loop/compare.h"
#include "client/loop/loop_internal.h"
#include "client/loop/measurement_file.h"
#include "client/summary_stats.h"
#include "client/write_file.h"
#include "fmt/format.h"

namespace crosscut::loop_detail {
namespace {

using dem::scenario::ConditionText;
using dem::scenario::Measurement;

}  // namespace

absl::StatusOr<v1::JobList> RunSweep(ServiceSession& session, const std::string& yaml,
                                     const std::string& what, bool quiet, int64_t* sweep_id,
                                     int* rc) {
  if (absl::Status s = session.StartWorkers(); !s.ok()) {
    *rc = 1;
    return s;
  }
  Client& client = session.client();
  if ((*rc = SubmitYaml(client, yaml, sweep_id, what)) != 0) return absl::AbortedError("submit");
  v1::SweepStatus last;
  const int watched = Watch(client, *sweep_id, {quiet, 300.0}, &last);
  // Only a sweep with every job ended is compared: a watch that lost the server returns
  // while jobs still run, and figures from some of them would be stored as the whole.
  const bool ended = last.jobs() > 0 && last.done() + last.failed() + last.cancelled() == last.jobs();
  if (watched == 3 || !ended || last.done() == 0) {
    if (!ended) {
      std::cerr << fmt::format("{}: sweep {} has not ended ({} of {} jobs done); run the "
                               "command again to pick up its results\n",
                               what, *sweep_id, last.done(), last.jobs());
    }
    *rc = watched != 0 ? watched : 1;
    return absl::AbortedError("watch");
  }
  if (watched != 0) {
    std::cerr << fmt::format("{}: {} of {} jobs failed; the figures rest on the others\n", what,
                             last.failed(), last.jobs());
  }
  v1::SweepRef ref;
  ref.set_sweep_id(*sweep_id);
  v1::JobList jobs;
  grpc::Status s = client.sweeps().ListJobs(client.Context().get(), ref, &jobs);
  if (!s.ok()) {
    *rc = Fail(what, s, client.server());
    return absl::UnavailableError(s.error_message());
  }
  *rc = 0;
  return jobs;
}

namespace {

std::string Num(double v) { return FormatFigure(v); }

void PrintCompareJson(const LoopCommands& c, const ComparisonReport& r, int64_t id) {
  std::string rows;
  for (const RowComparison& row : r.rows) {
    rows += fmt::format(
        "{}\n    {{\"scenario\": \"{}\", \"condition\": \"{}\", \"observable\": \"{}\", "
        "\"unit\": \"{}\", \"measured\": {}, \"sd\": {}, \"repeats\": {}, \"u\": {}, "
        "\"predicted\": {}, \"se\": {}, \"n\": {}, \"z\": {}, \"flag\": {}}}",
        rows.empty() ? "" : ",", JsonEscape(row.measured.scenario),
        JsonEscape(ConditionText(row.measured.condition)), JsonEscape(row.measured.observable),
        JsonEscape(row.measured.unit), JsonNumber(row.measured.value),
        JsonNumber(row.measured.sd), row.measured.repeats, JsonNumber(row.u),
        JsonNumber(row.predicted), JsonNumber(row.se), row.n, JsonNumber(row.z),
        row.flag ? "true" : "false");
  }
  std::cout << fmt::format(
      "{{\"model\": \"{}\", \"measurements\": \"{}\", \"scale\": \"{}\", \"replicates\": {}, "
      "\"kernel_version\": \"{}\", \"comparison_id\": {}, \"se_estimated\": {}, \"chi2\": {}, "
      "\"dof\": {}, \"chi2_per_dof\": {}, \"rows\": [{}\n]}}\n",
      JsonEscape(c.model), JsonEscape(c.measurements), c.scale, c.replicates,
      JsonEscape(r.kernel_version), id, r.se_estimated ? "true" : "false", JsonNumber(r.chi2),
      r.dof, JsonNumber(r.chi2_per_dof()), rows);
}

void PrintCompareTable(const LoopCommands& c, const ComparisonReport& r) {
  Table t;
  t.columns = {"scenario", "condition", "observable", "measured", "predicted", "n", "z", ""};
  for (const RowComparison& row : r.rows) {
    const std::string condition = ConditionText(row.measured.condition);
    t.rows.push_back(
        {row.measured.scenario, condition.empty() ? std::string("defaults") : condition,
         row.measured.observable,
         fmt::format("{} +/- {}{}", Num(row.measured.value), Num(row.u), UnitSuffix(row.measured.unit)),
         row.n == 0 ? std::string("no value")
                    : fmt::format("{} +/- {}", Num(row.predicted),
                                  std::isfinite(row.se) ? Num(row.se) : std::string("(SE n/a)")),
         fmt::format("{}/{}", row.n, row.runs), std::isfinite(row.z) ? fmt::format("{:+.2f}", row.z) : "-",
         std::string(row.flag ? "|z|>2" : "")});
  }
  std::cout << fmt::format(
      "Model '{}' against '{}' at {} scale, {} replicates (paired seeds 1..{}), kernel {}\n",
      c.model, c.measurements, c.scale, c.replicates, c.replicates, r.kernel_version);
  t.Print(std::cout, Format::kTable);
  std::cout << fmt::format("chi^2 = {:.4g} over {} rows: chi^2/dof = {:.3g}\n\n", r.chi2, r.dof,
                           r.chi2_per_dof());
  Table o;
  o.columns = {"observable", "rows", "RMSE", "mean z"};
  for (const ObservableSummary& s : r.observables) {
    o.rows.push_back({s.scenario + "." + s.observable, s.rows,
                      Num(s.rmse) + UnitSuffix(s.unit),
                      std::isfinite(s.mean_z) ? fmt::format("{:+.2f}", s.mean_z) : "-"});
  }
  o.Print(std::cout, Format::kTable);
  if (!r.se_estimated) {
    std::cout << fmt::format(
        "\nSE not estimated where fewer than {} replicates gave a value (SE n/a): there z "
        "rests on the measurement's uncertainty alone and overstates |z| by the model's "
        "own replicate noise; run --replicates {} or more\n",
        kMinReplicatesForSe, kMinReplicatesForSe);
  }
  bool identical = false;
  for (const RowComparison& row : r.rows) identical = identical || (row.n >= kMinReplicatesForSe && row.se == 0.0);
  if (identical) {
    std::cout << "\nSE 0 where every replicate gave the same value: right for a deterministic "
                 "scenario (the sphere drop), but for a cutter group of a few particles a stroke "
                 "it is counting, not certainty (0 of 4 sampled reads 0 +/- 0): such a row's z "
                 "overstates the misfit; run more strokes (cuts) or seeds\n";
  }
  const std::vector<std::string> fails = WhereItFails(r);
  std::cout << (fails.empty() ? "\nEvery row is within 2 sigma of its measurement.\n"
                              : "\nWhere it fails:\n");
  for (const std::string& f : fails) std::cout << "  - " << f << "\n";
}

void PrintCompareCsv(const ComparisonReport& r) {
  Table t;
  t.columns = {"scenario", "condition", "observable", "unit", "measured", "sd", "repeats",
               "u", "predicted", "se", "n", "runs", "z", "flag"};
  for (const RowComparison& row : r.rows) {
    t.rows.push_back({row.measured.scenario, ConditionText(row.measured.condition),
                      row.measured.observable, row.measured.unit, row.measured.value,
                      row.measured.sd, row.measured.repeats, row.u,
                      row.predicted, row.se, row.n, row.runs, row.z, row.flag});
  }
  t.Print(std::cout, Format::kCsv);
}

absl::StatusOr<int64_t> Record(Client& client, const LoopCommands& c, const ComparisonReport& r,
                               int64_t sweep_id) {
  v1::Comparison out;
  out.set_model(c.model);
  out.set_measurement_set(c.measurements);
  out.set_scale(c.scale);
  out.set_kernel_version(r.kernel_version);
  out.set_replicates(c.replicates);
  out.set_sweep_id(sweep_id);
  out.set_chi2(r.chi2);
  out.set_dof(r.dof);
  for (const RowComparison& row : r.rows) {
    v1::ComparisonRow* p = out.add_rows();
    p->set_scenario(row.measured.scenario);
    p->set_condition(ConditionText(row.measured.condition));
    p->set_observable(row.measured.observable);
    p->set_measured(row.measured.value);
    p->set_sd(row.measured.sd);
    p->set_repeats(row.measured.repeats);
    p->set_u(row.u);
    p->set_predicted(row.predicted);
    p->set_se(row.se);
    p->set_n(row.n);
    p->set_z(row.z);
  }
  v1::ComparisonRef ref;
  grpc::Status s = client.loop().RecordComparison(client.Context().get(), out, &ref);
  if (!s.ok()) return absl::UnavailableError(s.error_message());
  return ref.id();
}

}  // namespace

int RunCompare(const LoopCommands& c) {
  std::unique_ptr<ServiceSession> session = OpenSession(c, "compare");
  if (!session) return 1;
  return CompareInSession(*session, c);
}

absl::StatusOr<StoredComparison> CompareAndStore(ServiceSession& session, const LoopCommands& c,
                                                 int* rc) {
  Client& client = session.client();
  absl::StatusOr<std::string> spec = FetchModelSpec(client, c.model, "compare: --model", rc);
  if (!spec.ok()) return spec.status();
  absl::StatusOr<std::vector<Measurement>> rows =
      FetchSet(client, c.measurements, "compare: --measurements", rc);
  if (!rows.ok()) return rows.status();
  const std::string yaml = PredictionSpecYaml(
      *rows, absl::StrFormat("compare %s on %s", c.model, c.measurements), *spec, c.scale,
      c.replicates, 1);
  StoredComparison out;
  absl::StatusOr<v1::JobList> jobs = RunSweep(session, yaml, "compare", c.quiet, &out.sweep_id, rc);
  if (!jobs.ok()) return jobs.status();
  out.report = Compare(*rows, *jobs);
  absl::StatusOr<int64_t> id = Record(client, c, out.report, out.sweep_id);
  if (!id.ok()) {
    std::cerr << "compare: the comparison was not stored: " << id.status().message() << "\n";
    *rc = 1;
    return id.status();
  }
  out.id = *id;
  return out;
}

int CompareInSession(ServiceSession& session, const LoopCommands& c) {
  int rc = 0;
  absl::StatusOr<StoredComparison> stored = CompareAndStore(session, c, &rc);
  if (!stored.ok()) return rc != 0 ? rc : 1;
  PrintComparison(session, c, *stored);
  return 0;
}

void PrintComparison(ServiceSession& session, const LoopCommands& c,
                     const StoredComparison& stored_comparison) {
  const StoredComparison* stored = &stored_comparison;
  if (c.format == Format::kJson) {
    PrintCompareJson(c, stored->report, stored->id);
  } else if (c.format == Format::kCsv) {
    PrintCompareCsv(stored->report);
  } else {
    PrintCompareTable(c, stored->report);
  }
  std::cerr << fmt::format("compare: comparison {} stored in {} (sweep {}; crosscut history)\n",
                           stored->id, session.where(), stored->sweep_id);
}

int RunHistory(const LoopCommands& c) {
  std::unique_ptr<ServiceSession> session = OpenSession(c, "history");
  if (!session) return 1;
  Client& client = session->client();
  v1::ListComparisonsRequest request;
  request.set_measurement_set(c.measurements);
  v1::ComparisonList list;
  grpc::Status s = client.loop().ListComparisons(client.Context().get(), request, &list);
  if (!s.ok()) return Fail("history", s, client.server());
  Table t;
  t.columns = {"comparison", "model", "parent", "measurements", "scale", "chi2_per_dof",
               "dof", "kernel_version", "compared_at"};
  for (const v1::Comparison& x : list.comparisons()) {
    t.rows.push_back({x.id(), x.model(), x.has_parent() ? x.parent() : std::string("-"),
                      x.measurement_set(), x.scale(),
                      x.dof() > 0 ? Cell(x.chi2() / static_cast<double>(x.dof())) : Cell(std::nan("")),
                      x.dof(), x.kernel_version(), x.created_at()});
  }
  t.Print(std::cout, c.format);
  return 0;
}

namespace {

// --noise OBSERVABLE=SD,...: an observable with or without its scenario in front.
absl::StatusOr<std::map<std::string, double>> ParseNoise(const std::string& text) {
  std::map<std::string, double> out;
  std::stringstream items(text);
  std::string item;
  while (std::getline(items, item, ',')) {
    const size_t eq = item.find('=');
    char* end = nullptr;
    const double sd = eq == std::string::npos ? 0.0 : std::strtod(item.c_str() + eq + 1, &end);
    if (eq == std::string::npos || end == item.c_str() + eq + 1 || *end != '\0' ||
        !(sd > 0.0) || !std::isfinite(sd)) {
      return absl::InvalidArgumentError(absl::StrFormat(
          "--noise: '%s' must read OBSERVABLE=SD with SD > 0, e.g. repose_angle_deg=1.5", item));
    }
    out[item.substr(0, eq)] = sd;
  }
  return out;
}

// A standard normal draw by Box-Muller from the 64-bit Mersenne twister, whose output the
// standard fixes (std::normal_distribution's is the library's own): the same noise on
// every platform.
double StandardNormal(std::mt19937_64& rng) {
  const double u1 = (static_cast<double>(rng() >> 11) + 0.5) / 9007199254740992.0;
  const double u2 = static_cast<double>(rng() >> 11) / 9007199254740992.0;
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
}

}  // namespace

absl::StatusOr<std::vector<Measurement>> SynthesizeInSession(ServiceSession& session,
                                                             const LoopCommands& c,
                                                             const std::vector<Measurement>& rows,
                                                             const std::vector<double>& noise_sd,
                                                             int* rc) {
  int64_t sweep_id = 0;
  const std::string yaml =
      PredictionSpecYaml(rows, "synth", c.truth, c.scale, c.repeats, SynthFirstSeed(c.seed));
  absl::StatusOr<v1::JobList> jobs = RunSweep(session, yaml, "synth", c.quiet, &sweep_id, rc);
  if (!jobs.ok()) return jobs.status();
  const ComparisonReport truth = Compare(rows, *jobs);
  std::mt19937_64 rng(static_cast<uint64_t>(c.seed));
  std::vector<Measurement> out;
  for (size_t k = 0; k < truth.rows.size(); ++k) {
    const RowComparison& r = truth.rows[k];
    const double e = StandardNormal(rng);  // drawn for every row, so rows keep their noise
    if (r.n == 0) {
      std::cerr << fmt::format("synth: {}:{}: {} gave no value at {} (left out)\n", r.measured.file,
                               r.measured.line, r.measured.observable,
                               ConditionText(r.measured.condition));
      continue;
    }
    // The value a lab would report: the truth's mean over its repeats plus the
    // instrument's noise; its standard uncertainty covers both.
    const double mean_se2 = r.n > 1 ? r.sd * r.sd / static_cast<double>(r.n) : 0.0;
    Measurement m = r.measured;
    m.file.clear();
    m.line = 0;
    m.value = r.predicted + noise_sd[k] * e;
    m.sd = std::sqrt(noise_sd[k] * noise_sd[k] + mean_se2);
    m.repeats = 1;
    m.source = "synthetic";
    out.push_back(m);
  }
  return out;
}

absl::StatusOr<std::vector<double>> NoiseSds(const LoopCommands& c,
                                             const std::vector<Measurement>& rows) {
  absl::StatusOr<std::map<std::string, double>> noise = ParseNoise(c.noise);
  if (!noise.ok()) return noise.status();
  for (const auto& [key, sd] : *noise) {
    bool used = false;
    for (const Measurement& m : rows) used = used || key == m.observable || key == m.scenario + "." + m.observable;
    if (!used) {
      std::string reported;
      for (size_t k = 0; k < rows.size(); ++k)
        reported += (k ? ", " : "") + rows[k].scenario + "." + rows[k].observable;
      return absl::InvalidArgumentError(
          fmt::format("--noise: {} is not an observable of {} (they report: {})", key,
                      absl::StrJoin(c.conditions, ","), reported));
    }
  }
  std::vector<double> noise_sd;
  for (const Measurement& m : rows) {
    const auto full = noise->find(m.scenario + "." + m.observable);
    const auto bare = noise->find(m.observable);
    const double sd = full != noise->end() ? full->second
                      : bare != noise->end() ? bare->second : c.noise_default;
    if (!std::isfinite(sd)) {
      return absl::InvalidArgumentError(fmt::format(
          "{}:{}: observable={} has no measurement sd: give --noise {}=SD or --noise-default SD",
          m.file, m.line, m.observable, m.observable));
    }
    noise_sd.push_back(sd);
  }
  return noise_sd;
}

int RunSynth(const LoopCommands& c) {
  absl::StatusOr<std::vector<Measurement>> rows = ReadConditionsFiles(c.conditions);
  if (!rows.ok()) {
    std::cerr << "synth: --conditions: " << rows.status().message() << "\n";
    return 2;
  }
  absl::StatusOr<std::vector<double>> noise_sd = NoiseSds(c, *rows);
  if (!noise_sd.ok()) {
    std::cerr << "synth: " << noise_sd.status().message() << "\n";
    return 2;
  }
  std::unique_ptr<ServiceSession> session = OpenSession(c, "synth");
  if (!session) return 1;
  int rc = 0;
  absl::StatusOr<std::vector<Measurement>> synthetic =
      SynthesizeInSession(*session, c, *rows, *noise_sd, &rc);
  if (!synthetic.ok()) return rc != 0 ? rc : 1;
  const std::vector<Measurement>& out = *synthetic;
  if (absl::Status w = WriteFileWhole(c.out_path, MeasurementCsv(out), "synth: --out"); !w.ok()) {
    std::cerr << w.message() << "\n";
    return 1;
  }
  std::cerr << fmt::format("synth: {} measured values to {} (runs in {})\n", out.size(),
                           c.out_path, session->where());
  return 0;
}

}  // namespace crosscut::loop_detail
