#include "client/loop/loop_commands.h"

#include "client/write_file.h"

#include <filesystem>
#include <fstream>
#include <iostream>

#include "absl/strings/str_format.h"
#include "client/format_option.h"
#include "client/loop/loop_internal.h"
#include "client/loop/measurement_file.h"
#include "dem/model_spec.h"
#include "dem/scenarios/common.h"
#include "fmt/format.h"
#include "server/convert_loop.h"
#include "spdlog/spdlog.h"

namespace crosscut {
namespace loop_detail {

using dem::scenario::Measurement;

std::unique_ptr<ServiceSession> OpenSession(const LoopCommands& c, const std::string& what) {
  // An embedded server's and workers' info lines would bury the output; --log-level debug
  // brings them back (as crosscut run does).
  if (!c.session.remote && spdlog::get_level() == spdlog::level::info)
    spdlog::set_level(spdlog::level::warn);
  SessionOptions options = c.session;
  options.holder = "crosscut " + what;
  absl::StatusOr<std::unique_ptr<ServiceSession>> session = ServiceSession::Open(options);
  if (!session.ok()) {
    std::cerr << what << ": " << session.status().message() << "\n";
    return nullptr;
  }
  return std::move(*session);
}

absl::StatusOr<std::vector<Measurement>> FetchSet(Client& client, const std::string& name,
                                                  const std::string& what, int* rc) {
  v1::MeasurementSetRef ref;
  ref.set_name(name);
  v1::MeasurementSet set;
  grpc::Status s = client.loop().GetMeasurementSet(client.Context().get(), ref, &set);
  if (!s.ok()) {
    *rc = Fail(what, s, client.server());
    return absl::NotFoundError(s.error_message());
  }
  std::vector<Measurement> rows;
  for (const v1::Measurement& m : set.rows()) rows.push_back(FromMeasurementProto(m));
  return rows;
}

absl::StatusOr<std::string> FetchModelSpec(Client& client, const std::string& name,
                                           const std::string& what, int* rc) {
  v1::ModelVersionRef ref;
  ref.set_name(name);
  v1::ModelVersion version;
  grpc::Status s = client.loop().GetModelVersion(client.Context().get(), ref, &version);
  if (!s.ok()) {
    *rc = Fail(what, s, client.server());
    return absl::NotFoundError(s.error_message());
  }
  return version.spec();
}

}  // namespace loop_detail

namespace {

using dem::scenario::Measurement;
using loop_detail::FetchSet;
using loop_detail::OpenSession;

// ---- measurements -------------------------------------------------------------------

int Import(const LoopCommands& c) {
  absl::StatusOr<std::vector<Measurement>> rows = ReadMeasurementFile(c.file);
  if (!rows.ok()) {
    std::cerr << "measurements import: " << rows.status().message() << "\n";
    return 2;
  }
  std::unique_ptr<ServiceSession> session = OpenSession(c, "measurements import");
  if (!session) return 1;
  v1::MeasurementSet set;
  set.set_name(c.set_name);
  set.set_source_file(c.file);
  for (const Measurement& m : *rows) *set.add_rows() = ToMeasurementProto(m);
  v1::MeasurementSet stored;
  Client& client = session->client();
  grpc::Status s = client.loop().ImportMeasurements(client.Context().get(), set, &stored);
  if (!s.ok()) return Fail("measurements import", s, client.server());
  std::cerr << fmt::format("measurements import: {} row{} of {} stored as '{}' in {}\n",
                           stored.row_count(), stored.row_count() == 1 ? "" : "s", c.file,
                           stored.name(), session->where());
  return 0;
}

int ListSets(const LoopCommands& c) {
  std::unique_ptr<ServiceSession> session = OpenSession(c, "measurements list");
  if (!session) return 1;
  Client& client = session->client();
  v1::MeasurementSetList list;
  grpc::Status s = client.loop().ListMeasurementSets(client.Context().get(),
                                                     v1::ListMeasurementSetsRequest(), &list);
  if (!s.ok()) return Fail("measurements list", s, client.server());
  Table t;
  t.columns = {"name", "rows", "source_file", "imported_at"};
  for (const v1::MeasurementSet& m : list.sets())
    t.rows.push_back({m.name(), m.row_count(), m.source_file(), m.imported_at()});
  t.Print(std::cout, c.format);
  return 0;
}

int ShowOrExportSet(const LoopCommands& c, bool as_csv) {
  const std::string what = as_csv ? "measurements export" : "measurements show";
  std::unique_ptr<ServiceSession> session = OpenSession(c, what);
  if (!session) return 1;
  int rc = 1;
  absl::StatusOr<std::vector<Measurement>> rows = FetchSet(session->client(), c.set_name, what, &rc);
  if (!rows.ok()) return rc;
  if (as_csv) {
    const std::string csv = MeasurementCsv(*rows);
    if (c.out_path.empty()) {
      std::cout << csv;
      return 0;
    }
    if (absl::Status w = WriteFileWhole(c.out_path, csv, what + ": --out"); !w.ok()) {
      std::cerr << w.message() << "\n";
      return 1;
    }
    std::cerr << fmt::format("{}: {} rows of '{}' to {}\n", what, rows->size(), c.set_name,
                             c.out_path);
    return 0;
  }
  Table t;
  t.columns = {"line", "scenario", "condition", "observable", "value", "sd", "repeats", "unit",
               "source"};
  for (const Measurement& m : *rows) {
    t.rows.push_back({m.line, m.scenario, dem::scenario::ConditionText(m.condition), m.observable,
                      m.value, m.sd, m.repeats, m.unit, m.source});
  }
  t.Print(std::cout, c.format);
  return 0;
}

// ---- model versions -----------------------------------------------------------------

int SaveModel(const LoopCommands& c) {
  absl::StatusOr<dem::ModelSpec> spec = dem::scenario::ParseModelOrName(c.spec);
  if (!spec.ok()) {
    std::cerr << "model save: " << spec.status().message() << "\n";
    return 2;
  }
  std::unique_ptr<ServiceSession> session = OpenSession(c, "model save");
  if (!session) return 1;
  v1::ModelVersion version;
  version.set_name(c.version);
  version.set_spec(dem::WithEveryParameter(*spec).ToString());
  if (c.has_parent) version.set_parent(c.parent);
  version.set_note(c.note);
  v1::ModelVersion saved;
  Client& client = session->client();
  grpc::Status s = client.loop().SaveModelVersion(client.Context().get(), version, &saved);
  if (!s.ok()) return Fail("model save", s, client.server());
  std::cerr << fmt::format("model save: version '{}'{} in {}\n", saved.name(),
                           saved.has_parent() ? " (parent " + saved.parent() + ")" : "",
                           session->where());
  std::cout << saved.spec() << "\n";
  return 0;
}

int ListModels(const LoopCommands& c) {
  std::unique_ptr<ServiceSession> session = OpenSession(c, "model list");
  if (!session) return 1;
  Client& client = session->client();
  v1::ModelVersionList list;
  grpc::Status s = client.loop().ListModelVersions(client.Context().get(),
                                                   v1::ListModelVersionsRequest(), &list);
  if (!s.ok()) return Fail("model list", s, client.server());
  Table t;
  t.columns = {"name", "parent", "created", "note", "spec"};
  for (const v1::ModelVersion& v : list.versions()) {
    t.rows.push_back({v.name(), v.has_parent() ? v.parent() : std::string("-"), v.created_at(),
                      v.note(), v.spec()});
  }
  t.Print(std::cout, c.format);
  return 0;
}

int ShowModel(const LoopCommands& c) {
  std::unique_ptr<ServiceSession> session = OpenSession(c, "model show");
  if (!session) return 1;
  Client& client = session->client();
  v1::ModelVersionRef ref;
  ref.set_name(c.version);
  v1::ModelVersion v;
  grpc::Status s = client.loop().GetModelVersion(client.Context().get(), ref, &v);
  if (!s.ok()) return Fail("model show", s, client.server());
  if (c.format == Format::kJson) {
    std::cout << fmt::format(
        "{{\"name\": \"{}\", \"spec\": \"{}\", \"parent\": {}, \"note\": \"{}\", \"created\": "
        "\"{}\"}}\n",
        JsonEscape(v.name()), JsonEscape(v.spec()),
        v.has_parent() ? "\"" + JsonEscape(v.parent()) + "\"" : std::string("null"),
        JsonEscape(v.note()), JsonEscape(v.created_at()));
    return 0;
  }
  Table t;
  t.columns = {"field", "value"};
  t.rows = {{std::string("name"), v.name()},
            {std::string("spec"), v.spec()},
            {std::string("parent"), v.has_parent() ? v.parent() : std::string("-")},
            {std::string("note"), v.note()},
            {std::string("created"), v.created_at()}};
  t.Print(std::cout, c.format);
  return 0;
}

}  // namespace

int64_t SynthFirstSeed(int64_t seed) { return 1'000'000'000 + 1000 * seed; }

void AddLoopCommands(CLI::App& app, CLI::App* model, LoopCommands& c) {
  auto session = [&c](CLI::App* sub) { AddSessionOptions(sub, &c.session); };
  CLI::App* measurements =
      app.add_subcommand("measurements", "measurement sets in the results DB (docs/measurements.md)");
  measurements->require_subcommand(1);
  c.import = measurements->add_subcommand("import", "check a measurement CSV and store it whole");
  c.import->add_option("file", c.file, "measurement CSV")->required()->check(CLI::ExistingFile);
  c.import->add_option("--name", c.set_name, "the set's name")->required();
  c.list_sets = measurements->add_subcommand("list", "the stored sets");
  c.show_set = measurements->add_subcommand("show", "a stored set's rows");
  c.export_set = measurements->add_subcommand("export", "a stored set as the CSV it reads from");
  for (CLI::App* sub : {c.show_set, c.export_set})
    sub->add_option("name", c.set_name, "the set's name")->required();
  c.export_set->add_option("--out", c.out_path, "file to write (default: stdout)");
  for (CLI::App* sub : {c.import, c.list_sets, c.show_set, c.export_set}) session(sub);
  for (CLI::App* sub : {c.list_sets, c.show_set}) AddFormatOption(sub, &c.format);

  c.save_model = model->add_subcommand("save", "store a model version: NAME and its full spec");
  c.save_model->add_option("name", c.version, "the version's name")->required();
  c.save_model->add_option("spec", c.spec, "a model spec or a named model (crosscut model)")
      ->required();
  c.save_model
      ->add_option_function<std::string>(
          "--parent",
          [&c](const std::string& p) {
            c.parent = p;
            c.has_parent = true;
          },
          "the version it derives from")
      ->type_name("NAME");
  c.save_model->add_option("--note", c.note, "what changed and why");
  c.list_models = model->add_subcommand("list", "the stored model versions, oldest first");
  c.show_model = model->add_subcommand("show", "one model version");
  c.show_model->add_option("name", c.version, "the version's name")->required();
  for (CLI::App* sub : {c.save_model, c.list_models, c.show_model}) session(sub);
  for (CLI::App* sub : {c.list_models, c.show_model}) AddFormatOption(sub, &c.format);

  c.compare = app.add_subcommand(
      "compare", "the model against a measurement set: z per row, chi^2, where it fails");
  c.synth = app.add_subcommand(
      "synth", "measurements simulated from a truth model with noise, for blind trials");
  c.synth->add_option("--truth", c.truth, "the truth's model spec")->required();
  c.synth
      ->add_option("--conditions", c.conditions,
                   "conditions CSV (data/conditions/); several, comma-separated, read as one")
      ->required()
      ->delimiter(',')
      ->check(CLI::ExistingFile);
  c.synth->add_option("--noise", c.noise, "measurement sd per observable: OBSERVABLE=SD,...");
  c.synth->add_option("--noise-default", c.noise_default, "measurement sd of the others")
      ->check(CLI::PositiveNumber);
  c.synth->add_option("--seed", c.seed, "seed of the truth's runs and of the noise")
      ->required()
      ->check(CLI::Range(int64_t(1), int64_t(100'000'000)));
  // Two at least: the file's sd must carry the truth's own replicate noise, which one run
  // cannot show.
  c.synth->add_option("--repeats", c.repeats, "truth runs per condition (2 to 100)")
      ->capture_default_str()
      ->check(CLI::Range(2, 100));
  c.synth->add_option("--out", c.out_path, "measurement CSV to write")->required();
  c.diagnose = app.add_subcommand(
      "diagnose", "which effect the model lacks: every candidate fitted, ranked and tested");
  c.diagnose->add_option("--report", c.report_path, "write the diagnosis's HTML page here (docs/report.md)");
  c.diagnose->add_option("--candidates", c.only_candidates, "only these candidates (comma-separated)")
      ->delimiter(',');
  c.diagnose->add_option("--exclude", c.exclude_candidates, "leave these candidates out")
      ->delimiter(',');
  c.fit = app.add_subcommand(
      "fit", "add one effect to a model, estimate it by simulation, save and compare the result");
  c.fit->add_option("--add", c.add_effect,
                    "the effect (a diagnose candidate), or NAME(parameter=value) to start there")
      ->required();
  c.fit->add_option("--retune", c.retune,
                    "calibrated parameters to re-tune beside it (comma-separated; default none)")
      ->delimiter(',');
  c.fit->add_option("--save", c.save_as, "the new model version's name")->required();
  c.identifiability = app.add_subcommand(
      "identifiability", "blind trials: hidden effects drawn at random, diagnosed and fitted");
  c.identifiability->add_option("--base", c.spec, "the base model's spec (the trials hide an effect it lacks)")
      ->required();
  c.identifiability
      ->add_option("--conditions", c.conditions,
                   "conditions CSV (data/conditions/); several, comma-separated, read as one")
      ->required()
      ->delimiter(',')
      ->check(CLI::ExistingFile);
  c.identifiability->add_option("--noise", c.noise, "measurement sd per observable: OBSERVABLE=SD,...");
  c.identifiability->add_option("--noise-default", c.noise_default, "measurement sd of the others")
      ->check(CLI::PositiveNumber);
  c.identifiability->add_option("--effects", c.only_candidates,
                                "the effects to hide (comma-separated; default every added-effect "
                                "candidate of the base)")
      ->delimiter(',');
  c.identifiability->add_option("--trials", c.trials, "trials (1 to 1000)")
      ->capture_default_str()
      ->check(CLI::Range(1, 1000));
  c.identifiability
      ->add_option("--levels", c.levels,
                   "instead of random draws, each effect at each of these strengths, as positions "
                   "in its diagnose span (-1 its low end, 1 its high end; comma-separated); no "
                   "decoys")
      ->delimiter(',')
      ->check(CLI::Range(-1.0, 1.0))
      ->excludes(c.identifiability->get_option("--trials"));
  c.identifiability->add_option("--seed", c.seed, "seed of the draws, the truths' runs and the noise")
      ->required()
      ->check(CLI::Range(int64_t(1), int64_t(1'000'000)));
  c.identifiability->add_option("--out", c.out_path, "directory for the truths' and the blind DB")
      ->required();
  c.identifiability->add_option("--repeats", c.repeats, "truth runs per condition (2 to 100)")
      ->capture_default_str()
      ->check(CLI::Range(2, 100));
  // The trials' two DBs are files under --out, served here: no --db or --server.
  c.identifiability
      ->add_option("--scale", c.scale, "tiny (lab tests: seconds a run), smoke, standard or paper")
      ->capture_default_str()
      ->check(CLI::IsMember(dem::scenario::ScaleNames()));
  // The model against a set: what compare, diagnose and fit take first.
  for (CLI::App* sub : {c.compare, c.diagnose, c.fit}) {
    sub->add_option("--model", c.model, "a stored model version (crosscut model list)")->required();
    sub->add_option("--measurements", c.measurements, "a stored set (crosscut measurements list)")
        ->required();
  }
  for (CLI::App* sub : {c.compare, c.synth, c.diagnose, c.fit}) {
    sub->add_option("--scale", c.scale, "tiny (lab tests: seconds a run), smoke, standard or paper")
        ->capture_default_str()
        ->check(CLI::IsMember(dem::scenario::ScaleNames()));
    sub->add_flag("--quiet", c.quiet, "no progress lines");
    session(sub);
  }
  for (CLI::App* sub : {c.compare, c.diagnose, c.fit, c.identifiability}) {
    sub->add_option("--replicates", c.replicates, "runs per condition, paired seeds 1..R")
        ->capture_default_str()
        ->check(CLI::Range(1, 100));
    AddFormatOption(sub, &c.format);
  }
  c.history = app.add_subcommand("history", "chi^2/dof of every comparison, oldest model first");
  c.history->add_option("--measurements", c.measurements, "only this set");
  session(c.history);
  AddFormatOption(c.history, &c.format);
}

int RunLoopCommand(LoopCommands& c) {
  // The truth's runs stay out of the DB the models are compared in: a blind trial's
  // comparisons never see the truth's spec, not even in a sweep's stored YAML.
  if (c.synth->parsed() && c.synth->count("--db") == 0) c.session.db_path = "crosscut-synth.db";
  if (c.synth->parsed() && c.session.remote) {
    std::cerr << "synth: warning: the truth's spec goes into " << c.session.connection.server
              << "'s sweeps; for a blind trial, compare on another server or --db file\n";
  }
  if (c.import->parsed()) return Import(c);
  if (c.list_sets->parsed()) return ListSets(c);
  if (c.show_set->parsed()) return ShowOrExportSet(c, false);
  if (c.export_set->parsed()) return ShowOrExportSet(c, true);
  if (c.save_model->parsed()) return SaveModel(c);
  if (c.list_models->parsed()) return ListModels(c);
  if (c.show_model->parsed()) return ShowModel(c);
  if (c.compare->parsed()) return loop_detail::RunCompare(c);
  if (c.history->parsed()) return loop_detail::RunHistory(c);
  if (c.synth->parsed()) return loop_detail::RunSynth(c);
  if (c.diagnose->parsed()) return loop_detail::RunDiagnose(c);
  if (c.fit->parsed()) return loop_detail::RunFit(c);
  if (c.identifiability->parsed()) return loop_detail::RunIdentifiability(c);
  return -1;
}

}  // namespace crosscut
