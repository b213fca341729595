#include "client/sweep_commands.h"

#include <grpcpp/grpcpp.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <map>
#include <sstream>
#include <thread>
#include <tuple>

#include "client/extraction_se.h"
#include "client/fse_free_cells.h"
#include "client/format_option.h"
#include "client/report/report_command.h"
#include "client/service_client.h"
#include "client/summary_stats.h"
#include "client/write_file.h"
#include "crosscut.grpc.pb.h"
#include "dem/scenarios/catalog.h"
#include "dem/scenarios/measurable.h"
#include "fmt/format.h"
#include "server/sweep_server.h"
#include "server/sweep_spec.h"
#include "spdlog/spdlog.h"
#include "worker/worker.h"

namespace crosscut {
namespace {

absl::StatusOr<std::string> SpecText(const SweepCommands& c) {
  if (!c.spec_path.empty() && !c.preset.empty()) {
    return absl::InvalidArgumentError("give a SPEC.yaml or --preset, not both");
  }
  if (!c.spec_path.empty()) {
    absl::StatusOr<std::string> text = ReadText(c.spec_path, "SPEC");
    if (!text.ok()) return text.status();
    return InlineOreFile(*text, std::filesystem::path(c.spec_path).parent_path().string(),
                         c.spec_path);
  }
  if (c.preset.empty()) return absl::InvalidArgumentError("give a SPEC.yaml or --preset paper");
  return PresetYaml(c.preset, c.scale, c.replicates);
}

Connection ConnectionOf(const SweepCommands& c) {
  return {c.server, c.token_file, c.tls_ca, c.deadline_s};
}

int Submit(const SweepCommands& c, Client& client, int64_t* sweep_id) {
  absl::StatusOr<std::string> spec = SpecText(c);
  if (!spec.ok()) {
    std::cerr << "submit: " << spec.status().message() << "\n";
    return 2;
  }
  return SubmitYaml(client, *spec, sweep_id, c.spec_path);
}

// Rows parameter and level in the sweep's order, one column per size group, and the
// largest replicate count of the row: the text tables of extraction and delimitation.
template <class CellMessage, class TextOf>
Table PivotBySizeGroup(const google::protobuf::RepeatedPtrField<CellMessage>& cells,
                       TextOf text_of) {
  std::vector<double> diameters;
  std::vector<std::pair<std::string, std::string>> rows;
  std::map<std::pair<std::string, std::string>, std::map<double, std::string>> texts;
  std::map<std::pair<std::string, std::string>, int64_t> counts;
  for (const CellMessage& c : cells) {
    if (std::find(diameters.begin(), diameters.end(), c.diameter_mm()) == diameters.end())
      diameters.push_back(c.diameter_mm());
    const auto key = std::pair(c.parameter(), c.level());
    if (!texts.count(key)) rows.push_back(key);
    texts[key][c.diameter_mm()] = text_of(c);
    counts[key] = std::max(counts[key], c.n());
  }
  Table t;
  t.columns = {"parameter", "level"};
  for (double d : diameters) t.columns.push_back(fmt::format("{:g} mm", d));
  t.columns.push_back("n");
  for (const auto& key : rows) {
    std::vector<Cell> row = {key.first, key.second};
    for (double d : diameters)
      row.push_back(texts[key].count(d) ? texts[key][d] : std::string("-"));
    row.push_back(counts[key]);
    t.rows.push_back(row);
  }
  return t;
}

absl::StatusOr<v1::JobList> FetchJobs(Client& client, int64_t sweep_id, grpc::Status* s) {
  v1::SweepRef ref;
  ref.set_sweep_id(sweep_id);
  v1::JobList jobs;
  *s = client.sweeps().ListJobs(client.Context().get(), ref, &jobs);
  if (!s->ok()) return absl::UnavailableError(s->error_message());
  return jobs;
}

// Eq. 1 and, beside it, Eq. 1 without the fundamental sampling error (docs/cutter.md).
int PrintExtraction(Client& client, int64_t sweep_id, Format format, std::ostream& out) {
  v1::SweepRef ref;
  ref.set_sweep_id(sweep_id);
  v1::ExtractionTable table;
  grpc::Status s = client.sweeps().GetExtraction(client.Context().get(), ref, &table);
  if (!s.ok()) return Fail("table extraction", s, client.server());
  absl::StatusOr<v1::JobList> jobs = FetchJobs(client, sweep_id, &s);
  if (!jobs.ok()) return Fail("table extraction", s, client.server());
  const std::map<FseFreeKey, FseFreeCell> fse_free = FseFreeByLevel(*jobs);
  const auto fse_free_of = [&](const v1::ExtractionCell& c) {
    const auto it = fse_free.find({c.parameter(), c.level(), c.diameter_mm()});
    return it == fse_free.end() ? FseFreeCell{std::nan(""), std::nan(""), "", 0, 0} : it->second;
  };
  const std::vector<double> se = ExtractionStandardErrors(table);
  Table t;
  if (format != Format::kTable) {
    t.columns = {"parameter",         "level",           "ore_diameter_mm", "extraction_mean_pct",
                 "extraction_sd_pct", "extraction_se_pct", "n",               "lot_count",
                 "sample_count",      "few_particles",   "fse_free_extraction_pct",
                 "fse_free_extraction_se_pct", "fse_free_se_basis", "ballistic_count"};
    for (int i = 0; i < table.cells_size(); ++i) {
      const v1::ExtractionCell& c = table.cells(i);
      const FseFreeCell f = fse_free_of(c);
      t.rows.push_back({c.parameter(), c.level(), c.diameter_mm(), c.mean_pct(),
                        std::isfinite(c.sd_pct()) ? Cell(c.sd_pct()) : Cell(std::nan("")),
                        se[i], c.n(), c.lot_count(), c.sample_count(),
                        c.lot_count() < kFewParticles, f.pct, f.se_pct, f.se_basis,
                        f.ballistic_count});
    }
    t.Print(out, format);
    return 0;
  }
  // The paper's Figures 6 to 14 as numbers, each with the lot particles behind it.
  bool any_few = false;
  std::map<const v1::ExtractionCell*, double> se_of;
  for (int i = 0; i < table.cells_size(); ++i) se_of[&table.cells(i)] = se[i];
  t = PivotBySizeGroup(table.cells(), [&](const v1::ExtractionCell& c) {
    const bool few = c.lot_count() < kFewParticles;
    any_few = any_few || few;
    const double e = se_of.at(&c);
    const std::string se_text = std::isfinite(e) ? fmt::format(" +/- {:.1f}", e) : "";
    return fmt::format("{:.1f}{} [{}]{}", c.mean_pct(), se_text, c.lot_count(), few ? "*" : "");
  });
  out << "Extraction (paper Eq. 1), % per size group of the ore, mean +/- SE over the replicates "
         "[lot particles behind it]\n";
  t.Print(out, format);
  if (any_few) {
    out << fmt::format(
        "* fewer than {} lot particles: one particle more or less moves the figure by 10 % or "
        "more\n",
        kFewParticles);
  }
  if (fse_free.empty()) return 0;
  Table free = PivotBySizeGroup(table.cells(), [&](const v1::ExtractionCell& c) {
    const FseFreeCell f = fse_free_of(c);
    if (!std::isfinite(f.pct)) return std::string("-");
    const std::string se_text = std::isfinite(f.se_pct) ? fmt::format(" +/- {:.1f}", f.se_pct) : "";
    return fmt::format("{:.1f}{} [{}]", f.pct, se_text, f.ballistic_count);
  });
  out << "\nWithout the fundamental sampling error (docs/cutter.md): the cutter's capture on an "
         "ideally mixed increment, % +/- SE (jackknife over 3 or more runs, else counting) "
         "[ballistic particles behind it]\n";
  free.Print(out, format);
  return 0;
}

int PrintBias(Client& client, int64_t sweep_id, Format format, std::ostream& out) {
  v1::SweepRef ref;
  ref.set_sweep_id(sweep_id);
  v1::BiasTable table;
  grpc::Status s = client.sweeps().GetBias(client.Context().get(), ref, &table);
  if (!s.ok()) return Fail("table bias", s, client.server());
  Table t;
  t.columns = {"parameter",        "level",         "lot_grade_g_t",
               "sample_grade_g_t", "bias_mean_pct", "bias_sd_pct",
               "ci95_low_pct",     "ci95_high_pct", "n"};
  for (const v1::BiasRow& r : table.rows()) {
    const double half =
        r.n() > 1 && std::isfinite(r.bias_sd_pct())
            ? StudentT95(static_cast<int>(r.n())) * r.bias_sd_pct() / std::sqrt(double(r.n()))
            : std::nan("");
    t.rows.push_back({r.parameter(), r.level(), r.lot_grade_g_t(), r.sample_grade_g_t(),
                      r.bias_mean_pct(), r.bias_sd_pct(), r.bias_mean_pct() - half,
                      r.bias_mean_pct() + half, r.n()});
  }
  if (format == Format::kTable) {
    Table text;
    text.columns = {"parameter", "level", "lot g/t",   "sample g/t",
                    "bias %",    "sd %",  "95 % CI %", "n"};
    for (const v1::BiasRow& r : table.rows()) {
      const double half =
          r.n() > 1 && std::isfinite(r.bias_sd_pct())
              ? StudentT95(static_cast<int>(r.n())) * r.bias_sd_pct() / std::sqrt(double(r.n()))
              : std::nan("");
      text.rows.push_back(
          {r.parameter(), r.level(), fmt::format("{:.3f}", r.lot_grade_g_t()),
           fmt::format("{:.3f}", r.sample_grade_g_t()), fmt::format("{:+.2f}", r.bias_mean_pct()),
           std::isfinite(r.bias_sd_pct()) ? fmt::format("{:.2f}", r.bias_sd_pct()) : "-",
           std::isfinite(half) ? fmt::format("{:+.2f} to {:+.2f}", r.bias_mean_pct() - half,
                                             r.bias_mean_pct() + half)
                               : "-",
           r.n()});
    }
    out << "Gold grade bias (paper Table 8): (sample - lot) / lot, mean over the replicates with a "
           "95 % CI\n";
    text.Print(out, format);
    return 0;
  }
  t.Print(out, format);
  return 0;
}

int PrintDelimitation(Client& client, int64_t sweep_id, Format format, std::ostream& out) {
  v1::SweepRef ref;
  ref.set_sweep_id(sweep_id);
  v1::DelimitationTable table;
  grpc::Status s = client.sweeps().GetDelimitation(client.Context().get(), ref, &table);
  if (!s.ok()) return Fail("table delimitation", s, client.server());
  auto share = [](int64_t part, int64_t whole) {
    return whole > 0 ? 100.0 * static_cast<double>(part) / static_cast<double>(whole)
                     : std::nan("");
  };
  Table t;
  if (format != Format::kTable) {
    t.columns = {"parameter",           "level",
                 "ore_diameter_mm",         "delimitation_pct",
                 "retention_pct",       "ballistic_count",
                 "delimited_count",     "turned_away_at_edges_pct",
                 "turned_away_in_clear_pct", "gained_pct",
                 "n"};
    for (const v1::DelimitationCell& c : table.cells()) {
      t.rows.push_back({c.parameter(), c.level(), c.diameter_mm(), c.delimitation_pct(),
                        c.retention_pct(), c.ballistic_count(), c.delimited_count(),
                        share(c.turned_away_at_edges_count(), c.ballistic_count()),
                        share(c.turned_away_in_clear_count(), c.ballistic_count()),
                        share(c.gained_count(), c.ballistic_count()), c.n()});
    }
    t.Print(out, format);
    return 0;
  }
  t = PivotBySizeGroup(table.cells(), [](const v1::DelimitationCell& c) {
    return std::isfinite(c.retention_pct())
               ? fmt::format("{:.0f} / {:.0f}", c.delimitation_pct(), c.retention_pct())
               : fmt::format("{:.0f} / -", c.delimitation_pct());
  });
  out << "Delimitation / retention (Gy), % per size group, pooled over the replicates: what "
         "passed between the lips of the ideal increment Q W / V, and what the cutter kept of "
         "that\n";
  t.Print(out, format);
  return 0;
}

// Every file is written whole beside its final name and renamed into place.
int Export(Client& client, int64_t sweep_id, const std::string& directory) {
  grpc::Status s;
  absl::StatusOr<v1::JobList> jobs = FetchJobs(client, sweep_id, &s);
  if (!jobs.ok()) return Fail("export", s, client.server());
  std::error_code ec;
  std::filesystem::create_directories(directory, ec);
  if (ec) {
    std::cerr << "export: --csv=" << directory << ": " << ec.message() << "\n";
    return 1;
  }
  Table job_table, tallies, observables;
  job_table.columns = {"job_id",
                       "parameter",
                       "level",
                       "replicate",
                       "seed",
                       "state",
                       "attempts",
                       "particles",
                       "steps",
                       "time_step_s",
                       "simulated_time_s",
                       "wall_seconds",
                       "obstructed",
                       "overflowed",
                       "held_mass_kg",
                       "mass_balance_ok",
                       "kernel_version",
                       "failure"};
  tallies.columns = {"job_id",         "parameter",   "level",
                     "replicate",      "ore_diameter_mm", "simulated_diameter_mm",
                     "grade_g_t",      "lot_mass_kg", "lot_count",
                     "sample_mass_kg", "sample_count"};
  for (const dem::scenario::DelimitationField& f : dem::scenario::kDelimitationFields)
    tallies.columns.emplace_back(f.name);
  tallies.columns.insert(tallies.columns.end(), {"delimitation_pct", "retention_pct"});
  observables.columns = {"job_id", "parameter", "level", "replicate", "name", "value"};
  for (const v1::JobRecord& j : jobs->jobs()) {
    const v1::Diagnostics& d = j.result().diagnostics();
    job_table.rows.push_back(
        {j.job_id(), j.parameter(), j.level(), int64_t(j.replicate()), int64_t(j.spec().seed()),
         std::string(v1::JobState_Name(j.state())), int64_t(j.attempts()), d.particles(), d.steps(),
         d.time_step_s(), d.simulated_time_s(), d.wall_seconds(), d.obstructed(), d.overflowed(),
         d.held_mass_kg(), d.mass_balance_ok(), j.result().kernel_version(), j.failure()});
    for (const v1::GroupTally& g : j.result().groups()) {
      tallies.rows.push_back({j.job_id(), j.parameter(), j.level(), int64_t(j.replicate()),
                              g.diameter_mm(), g.simulated_diameter_mm(), g.grade_g_t(),
                              g.lot_mass_kg(), g.lot_count(), g.sample_mass_kg(),
                              g.sample_count()});
      // A lab test's groups, and results reported before delimitation was kept, have none.
      constexpr double kNone = std::numeric_limits<double>::quiet_NaN();
      auto& row = tallies.rows.back();
      if (g.has_delimitation()) {
        const v1::Delimitation& d = g.delimitation();
        for (const dem::scenario::DelimitationField& f : dem::scenario::kDelimitationFields) {
          const google::protobuf::FieldDescriptor* field =
              v1::Delimitation::descriptor()->FindFieldByName(std::string(f.name));
          if (f.mass) {
            row.emplace_back(d.GetReflection()->GetDouble(d, field));
          } else {
            row.emplace_back(d.GetReflection()->GetInt64(d, field));
          }
        }
        row.insert(row.end(),
                   {100.0 * d.delimited_mass_kg() / d.ideal_mass_kg(),
                    d.delimited_mass_kg() > 0 ? 100.0 * g.sample_mass_kg() / d.delimited_mass_kg()
                                              : kNone});
      } else {
        row.insert(row.end(), 9, Cell(kNone));
      }
    }
    std::map<std::string, double> sorted(j.result().observables().begin(),
                                         j.result().observables().end());
    for (const auto& [name, value] : sorted) {
      observables.rows.push_back(
          {j.job_id(), j.parameter(), j.level(), int64_t(j.replicate()), name, value});
    }
  }
  std::ostringstream extraction, bias, delimitation;
  if (int rc = PrintExtraction(client, sweep_id, Format::kCsv, extraction); rc != 0) return rc;
  if (int rc = PrintBias(client, sweep_id, Format::kCsv, bias); rc != 0) return rc;
  if (int rc = PrintDelimitation(client, sweep_id, Format::kCsv, delimitation); rc != 0) return rc;
  std::vector<std::pair<std::string, std::string>> files;
  for (auto& [name, table] :
       std::vector<std::pair<std::string, Table*>>{{"jobs.csv", &job_table},
                                                   {"tallies.csv", &tallies},
                                                   {"observables.csv", &observables}}) {
    std::ostringstream text;
    table->Print(text, Format::kCsv);
    files.emplace_back(name, text.str());
  }
  files.emplace_back("extraction.csv", extraction.str());
  files.emplace_back("bias.csv", bias.str());
  files.emplace_back("delimitation.csv", delimitation.str());
  for (const auto& [name, text] : files) {
    if (absl::Status w = WriteFileWhole(std::filesystem::path(directory) / name, text, "export: --csv");
        !w.ok()) {
      std::cerr << w.message() << "\n";
      return 1;
    }
  }
  std::string names;
  for (const auto& file : files) names += (names.empty() ? "" : ", ") + file.first;
  std::cerr << fmt::format("export: sweep {}: {} jobs to {}/: {}\n", sweep_id, jobs->jobs_size(),
                           directory, names);
  return 0;
}

// "2 queued, 1 leased": the jobs of the sweep that are not done, by state.
std::string NotDone(const v1::SweepStatus& s) {
  std::string text;
  for (const auto& [n, state] :
       std::vector<std::pair<int64_t, const char*>>{{s.queued(), "queued"},
                                                    {s.leased(), "leased"},
                                                    {s.failed(), "failed"},
                                                    {s.cancelled(), "cancelled"}}) {
    if (n > 0) text += fmt::format("{}{} {}", text.empty() ? "" : ", ", n, state);
  }
  return text;
}

// A table covers the done jobs only: with none, there is nothing to print (exit 1,
// not an empty table that looks like a result); with some, stderr says how many.
int CheckSomethingToTabulate(Client& client, int64_t sweep_id, const std::string& what) {
  v1::SweepRef ref;
  ref.set_sweep_id(sweep_id);
  v1::SweepStatus s;
  grpc::Status st = client.sweeps().GetSweep(client.Context().get(), ref, &s);
  if (!st.ok()) return Fail(what, st, client.server());
  if (s.done() == s.jobs()) return 0;
  if (s.done() == 0) {
    std::cerr << fmt::format("{}: 0 of {} jobs done ({}); nothing to tabulate{}\n", what, s.jobs(),
                             NotDone(s),
                             s.finished() ? "" : fmt::format(" yet (crosscut watch {})", sweep_id));
    return 1;
  }
  std::cerr << fmt::format("{}: {} of {} jobs done ({}); the table covers those only\n", what,
                           s.done(), s.jobs(), NotDone(s));
  return 0;
}

int Status(Client& client, Format format) {
  v1::ListSweepsResponse response;
  grpc::Status s =
      client.sweeps().ListSweeps(client.Context().get(), v1::ListSweepsRequest(), &response);
  if (!s.ok()) return Fail("status", s, client.server());
  Table t;
  t.columns = {"sweep",  "name",   "scenario", "scale",     "jobs",       "done",
               "failed", "leased", "queued",   "cancelled", "mean_job_s", "created"};
  for (const v1::SweepStatus& w : response.sweeps()) {
    t.rows.push_back({w.sweep_id(), w.name(), w.scenario(), w.scale(), w.jobs(), w.done(),
                      w.failed(), w.leased(), w.queued(), w.cancelled(), w.mean_job_seconds(),
                      w.created_at()});
  }
  t.Print(std::cout, format);
  return 0;
}

// Lab tests and other scenarios report named observables: mean, sd and n per scenario,
// level and observable over the replicates.
int PrintObservables(Client& client, int64_t sweep_id, Format format, std::ostream& out) {
  grpc::Status s;
  absl::StatusOr<v1::JobList> jobs = FetchJobs(client, sweep_id, &s);
  if (!jobs.ok()) return Fail("table observables", s, client.server());
  std::vector<std::tuple<std::string, std::string, std::string>> order;
  std::map<std::tuple<std::string, std::string, std::string>, std::vector<double>> values;
  for (const v1::JobRecord& j : jobs->jobs()) {
    if (j.state() != v1::DONE) continue;
    std::map<std::string, double> sorted(j.result().observables().begin(),
                                         j.result().observables().end());
    for (const auto& [name, value] : sorted) {
      const auto key = std::tuple(j.spec().scenario(), j.level(), name);
      if (!values.count(key)) order.push_back(key);
      values[key].push_back(value);
    }
  }
  Table t;
  t.columns = {"scenario", "level", "observable", "mean", "sd", "n"};
  for (const auto& key : order) {
    const MeanSd m = Summarise(values[key]);
    t.rows.push_back({std::get<0>(key), std::get<1>(key), std::get<2>(key), m.mean,
                      values[key].size() > 1 ? Cell(m.sd) : Cell(std::nan("")),
                      int64_t(values[key].size())});
  }
  if (format == Format::kTable) out << "Observables per level, mean and sd over the replicates\n";
  t.Print(out, format);
  return 0;
}

// What `run` prints: its embedded server is gone afterwards, so every table of the sweep.
int PrintTables(Client& client, int64_t sweep_id, const std::string& scenario, Format format) {
  if (scenario.find("cutter") == std::string::npos)
    return PrintObservables(client, sweep_id, format, std::cout);
  if (int rc = PrintExtraction(client, sweep_id, format, std::cout); rc != 0) return rc;
  if (format == Format::kTable) std::cout << "\n";
  if (int rc = PrintBias(client, sweep_id, format, std::cout); rc != 0) return rc;
  if (format == Format::kTable) std::cout << "\n";
  return PrintDelimitation(client, sweep_id, format, std::cout);
}

// What a measurement may name (docs/measurements.md): each scenario's observables with
// their units; the cutter's per size group of the paper's ore.
int Observables(Format format) {
  Table t;
  t.columns = {"scenario", "observable", "unit", "help"};
  for (const std::string& name : dem::scenario::ScenarioNames()) {
    absl::StatusOr<std::vector<dem::scenario::ObservableSpec>> specs =
        dem::scenario::MeasurableObservables(name, dem::scenario::PaperOre());
    if (!specs.ok()) continue;
    for (const dem::scenario::ObservableSpec& o : *specs) t.rows.push_back({name, o.name, o.unit, o.help});
  }
  t.Print(std::cout, format);
  return 0;
}

int Scenarios(Format format) {
  Table t;
  t.columns = {"scenario", "parameter", "unit", "default", "help"};
  for (const std::string& name : dem::scenario::ScenarioNames()) {
    const absl::StatusOr<std::vector<dem::scenario::ScenarioParameter>> parameters =
        dem::scenario::ScenarioParameters(name);
    if (!parameters.ok()) continue;
    for (const dem::scenario::ScenarioParameter& p : *parameters) {
      if (p.default_value) {
        t.rows.push_back({name, p.name, p.unit, *p.default_value, p.help});
      } else {
        t.rows.push_back({name, p.name, p.unit, std::string("model's"), p.help});
      }
    }
  }
  t.Print(std::cout, format);
  return 0;
}

// One sweep on an embedded server and in-process workers on loopback.
int RunEmbedded(SweepCommands& c) {
  // The progress bar says what the per-job log lines would; --log-level debug brings them back.
  if (spdlog::get_level() == spdlog::level::info) spdlog::set_level(spdlog::level::warn);
  ServerOptions server_options;
  server_options.listen = "127.0.0.1:0";
  server_options.db_path = c.db_path;
  server_options.holder = "crosscut run";
  absl::StatusOr<std::unique_ptr<SweepServer>> server = SweepServer::Start(server_options);
  if (!server.ok()) {
    std::cerr << "run: " << server.status().message() << "\n";
    return 1;
  }
  SweepCommands local = c;
  local.server = (*server)->address();
  absl::StatusOr<Client> client = Client::Connect(ConnectionOf(local));
  if (!client.ok()) {
    std::cerr << "run: " << client.status().message() << "\n";
    return 2;
  }
  int64_t sweep_id = 0;
  if (int rc = Submit(local, *client, &sweep_id); rc != 0) return rc;
  WorkerOptions worker_options;
  worker_options.server = local.server;
  worker_options.jobs = c.jobs > 0 ? c.jobs : std::max(1u, std::thread::hardware_concurrency());
  worker_options.threads = c.threads;
  worker_options.name = "embedded";
  worker_options.idle_poll_s = 0.05;
  if (absl::Status v = Worker::Validate(worker_options); !v.ok()) {
    std::cerr << "run: " << v.message() << "\n";
    return 2;
  }
  std::atomic<bool> stop{false};
  Worker worker(worker_options);
  std::thread workers([&] { worker.Run(stop).IgnoreError(); });
  v1::SweepStatus last;
  const int watched = Watch(*client, sweep_id, {c.quiet, c.reconnect_s}, &last);
  stop = true;
  workers.join();
  const int printed = PrintTables(*client, sweep_id, last.scenario(), c.format);
  const std::string report =
      !c.report_path.empty()
          ? c.report_path
          : (std::filesystem::path(c.db_path).parent_path() / "report.html").string();
  if (absl::Status s = WriteSweepReport(*client, sweep_id, report); !s.ok()) {
    std::cerr << "run: " << s.message() << "\n";
    (*server)->Shutdown();
    return 1;
  }
  std::cerr << fmt::format("run: the sweep's report (figures and tables): {}\n", report);
  const bool cutter = last.scenario().find("cutter") != std::string::npos;
  std::cerr << fmt::format(
      "run: sweep {} in {}: {} done, {} failed; query it with sqlite3 {} \"{}\" (docs/db.md)\n",
      sweep_id, c.db_path, last.done(), last.failed(), c.db_path,
      cutter ? fmt::format("SELECT * FROM v_extraction WHERE sweep_id = {}", sweep_id)
             : fmt::format("SELECT j.level, o.name, o.value FROM observables o JOIN jobs j "
                           "ON j.id = o.job_id WHERE j.sweep_id = {}",
                           sweep_id));
  (*server)->Shutdown();
  return watched != 0 ? watched : printed;
}

}  // namespace

void AddSweepCommands(CLI::App& app, SweepCommands& c) {
  auto connection = [&c](CLI::App* sub) {
    sub->add_option("--server", c.server, "server address host:port")->capture_default_str();
    sub->add_option("--token-file", c.token_file, "file holding the server's bearer token");
    sub->add_option("--tls-ca", c.tls_ca, "PEM of the CA of the server's certificate (TLS on)");
    sub->add_option("--deadline", c.deadline_s, "deadline of each call, s")->capture_default_str();
  };
  auto spec_options = [&c](CLI::App* sub) {
    sub->add_option("spec", c.spec_path, "sweep spec YAML (docs/sweeps.md)")
        ->check(CLI::ExistingFile);
    sub->add_option("--preset", c.preset, "a built-in sweep: paper (its Table 2, 5 x 5 levels)");
    sub->add_option("--scale", c.scale, "preset scale: smoke, standard, paper")
        ->capture_default_str();
    sub->add_option("--replicates", c.replicates, "preset replicates")->capture_default_str();
  };
  auto id_option = [&c](CLI::App* sub) {
    sub->add_option("sweep", c.sweep_id, "sweep id")->required()->check(CLI::PositiveNumber);
  };

  c.submit = app.add_subcommand("submit", "submit a sweep to a server; prints its id last");
  spec_options(c.submit);
  connection(c.submit);
  c.watch = app.add_subcommand(
      "watch", "follow a sweep until it ends (exit 1 if a job failed, 3 if it was cancelled)");
  id_option(c.watch);
  connection(c.watch);
  c.watch
      ->add_option("--reconnect", c.reconnect_s, "how long to wait for a server that went away, s")
      ->capture_default_str();
  c.watch->add_flag("--quiet", c.quiet, "no progress lines, only the failures and the exit code");
  c.status = app.add_subcommand("status", "every sweep on the server with its job counts");
  connection(c.status);
  AddFormatOption(c.status, &c.format);
  c.cancel = app.add_subcommand("cancel", "cancel a sweep's queued and leased jobs");
  id_option(c.cancel);
  connection(c.cancel);
  c.table = app.add_subcommand(
      "table",
      "a sweep's extraction (paper Eq. 1), bias (paper Table 8), delimitation (Gy's two "
      "stages) or observables table");
  c.table
      ->add_option("kind", c.table_kind,
                   "extraction, bias, delimitation (cutter sweeps) or observables (lab tests, "
                   "any scenario)")
      ->required()
      ->check(CLI::IsMember({"extraction", "bias", "delimitation", "observables"}));
  id_option(c.table);
  connection(c.table);
  AddFormatOption(c.table, &c.format);
  c.exporter =
      app.add_subcommand("export", "write a sweep's jobs, tallies and tables as CSV files");
  id_option(c.exporter);
  c.exporter->add_option("--csv", c.csv_directory, "directory for the CSV files")->required();
  connection(c.exporter);
  c.run = app.add_subcommand(
      "run",
      "run a sweep here: embedded server, workers and SQLite file, then its tables (cutter: "
      "extraction, bias and delimitation; other scenarios: observables)");
  spec_options(c.run);
  c.run->add_option("--db", c.db_path, "results database file")->capture_default_str();
  c.run->add_option("--jobs", c.jobs, "jobs at once (0 = one per core)")->check(CLI::Range(0, 256));
  c.run->add_option("--threads", c.threads, "TBB threads per job")->check(CLI::Range(1, 1024));
  c.run->add_flag("--quiet", c.quiet, "no progress lines");
  c.run->add_option("--report", c.report_path,
                    "the sweep's HTML report (default: report.html beside the DB)");
  AddFormatOption(c.run, &c.format);
  c.scenarios =
      app.add_subcommand("scenarios", "every scenario a sweep can run, with its parameters");
  c.scenarios->add_flag("--observables", c.observables,
                        "list what each scenario reports that a measurement may name, with units");
  AddFormatOption(c.scenarios, &c.format);
}

int RunSweepCommand(SweepCommands& c) {
  if (c.scenarios->parsed()) return c.observables ? Observables(c.format) : Scenarios(c.format);
  if (c.run->parsed()) return RunEmbedded(c);
  const bool any = c.submit->parsed() || c.watch->parsed() || c.status->parsed() ||
                   c.cancel->parsed() || c.table->parsed() || c.exporter->parsed();
  if (!any) return -1;
  absl::StatusOr<Client> client = Client::Connect(ConnectionOf(c));
  if (!client.ok()) {
    std::cerr << client.status().message() << "\n";
    return 2;
  }
  if (c.submit->parsed()) {
    int64_t id = 0;
    if (int rc = Submit(c, *client, &id); rc != 0) return rc;
    std::cout << id << "\n";
    return 0;
  }
  if (c.watch->parsed()) {
    v1::SweepStatus last;
    const int rc = Watch(*client, c.sweep_id, {c.quiet, c.reconnect_s}, &last);
    if (last.finished()) {
      std::cerr << fmt::format("watch: its report: crosscut report {} --server {} --out sweep-{}.html\n",
                               c.sweep_id, c.server, c.sweep_id);
    }
    return rc;
  }
  if (c.status->parsed()) return Status(*client, c.format);
  if (c.cancel->parsed()) {
    v1::SweepRef ref;
    ref.set_sweep_id(c.sweep_id);
    v1::SweepStatus status;
    grpc::Status s = client->sweeps().CancelSweep(client->Context().get(), ref, &status);
    if (!s.ok()) return Fail("cancel", s, client->server());
    std::cerr << fmt::format("cancel: sweep {}: {} done, {} cancelled, {} failed\n", c.sweep_id,
                             status.done(), status.cancelled(), status.failed());
    return 0;
  }
  if (c.table->parsed()) {
    if (int rc = CheckSomethingToTabulate(*client, c.sweep_id, "table " + c.table_kind); rc != 0)
      return rc;
    if (c.table_kind == "observables")
      return PrintObservables(*client, c.sweep_id, c.format, std::cout);
    if (c.table_kind == "delimitation")
      return PrintDelimitation(*client, c.sweep_id, c.format, std::cout);
    return c.table_kind == "extraction" ? PrintExtraction(*client, c.sweep_id, c.format, std::cout)
                                        : PrintBias(*client, c.sweep_id, c.format, std::cout);
  }
  return Export(*client, c.sweep_id, c.csv_directory);
}

}  // namespace crosscut
