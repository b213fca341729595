#include "server/convert.h"

#include <google/protobuf/descriptor.h>

#include <cmath>

#include "absl/strings/str_format.h"

namespace crosscut {
namespace {

using dem::scenario::DelimitationField;
using dem::scenario::DelimitationOutcome;
using dem::scenario::kDelimitationFields;

// The proto's field of a table entry (same name; tests/server/convert_test.cpp checks
// that every entry has one, of its type, and that the proto has no other).
const google::protobuf::FieldDescriptor& ProtoField(const DelimitationField& f) {
  return *v1::Delimitation::descriptor()->FindFieldByName(std::string(f.name));
}

void ToDelimitation(const DelimitationOutcome& d, v1::Delimitation* out) {
  const google::protobuf::Reflection& reflection = *out->GetReflection();
  for (const DelimitationField& f : kDelimitationFields) {
    if (f.mass) {
      reflection.SetDouble(out, &ProtoField(f), d.*f.mass);
    } else {
      reflection.SetInt64(out, &ProtoField(f), d.*f.count);
    }
  }
}

DelimitationOutcome FromDelimitation(const v1::Delimitation& d) {
  const google::protobuf::Reflection& reflection = *d.GetReflection();
  DelimitationOutcome out;
  for (const DelimitationField& f : kDelimitationFields) {
    if (f.mass) {
      out.*f.mass = reflection.GetDouble(d, &ProtoField(f));
    } else {
      out.*f.count = reflection.GetInt64(d, &ProtoField(f));
    }
  }
  return out;
}

}  // namespace

v1::JobSpec ToJobSpec(const PlannedJob& job) {
  v1::JobSpec spec;
  spec.set_scenario(job.run.scenario);
  for (const auto& [name, value] : job.run.parameters) (*spec.mutable_parameters())[name] = value;
  spec.set_scale(dem::scenario::ScaleName(job.run.scale));
  spec.set_model_spec(job.run.model_spec);
  spec.set_seed(job.run.seed);
  spec.set_max_particles(job.run.max_particles);
  if (job.run.ore) spec.set_ore_yaml(dem::scenario::OreYaml(*job.run.ore));
  return spec;
}

db::NewSweep ToNewSweep(const SweepPlan& plan, const std::string& spec_yaml) {
  db::NewSweep sweep;
  sweep.name = plan.name;
  sweep.scenario = plan.scenario;
  sweep.scale = plan.scale_name;
  sweep.spec_yaml = spec_yaml;
  sweep.spec_hash = Fnv1a64Hex(spec_yaml);
  for (const PlannedJob& job : plan.jobs) {
    db::NewJob row;
    row.scenario = job.run.scenario;
    row.parameter = job.parameter;
    row.level = job.level;
    row.level_value = job.level_value;
    row.replicate = job.replicate;
    row.seed = job.run.seed;
    row.job_key = job.job_key;
    row.spec = ToJobSpec(job).SerializeAsString();
    sweep.jobs.push_back(std::move(row));
  }
  return sweep;
}

void ToSubmitSweepResponse(int64_t sweep_id, const db::NewSweep& sweep,
                           v1::SubmitSweepResponse* response) {
  response->set_sweep_id(sweep_id);
  response->set_jobs(static_cast<int64_t>(sweep.jobs.size()));
  response->set_spec_hash(sweep.spec_hash);
}

absl::StatusOr<db::ResultRow> ToResultRow(const v1::JobResult& result) {
  db::ResultRow row;
  row.kernel_version = result.kernel_version();
  const v1::Diagnostics& d = result.diagnostics();
  row.particles = d.particles();
  row.steps = d.steps();
  row.time_step_s = d.time_step_s();
  row.simulated_time_s = d.simulated_time_s();
  row.wall_seconds = d.wall_seconds();
  row.obstructed = d.obstructed();
  row.overflowed = d.overflowed();
  row.held_mass_kg = d.held_mass_kg();
  row.mass_balance_ok = d.mass_balance_ok();
  row.flowed = d.flowed();
  row.static_reached = d.static_reached();
  for (int k = 0; k < result.groups_size(); ++k) {
    const v1::GroupTally& g = result.groups(k);
    if (!(g.lot_mass_kg() >= 0 && g.sample_mass_kg() >= 0 && g.lot_count() >= 0 &&
          g.sample_count() >= 0 && g.diameter_mm() > 0)) {
      return absl::InvalidArgumentError(absl::StrFormat(
          "result.groups[%d]: diameter_mm=%g must be > 0 and lot_mass_kg=%g, sample_mass_kg=%g, "
          "lot_count=%d, sample_count=%d must be >= 0",
          k, g.diameter_mm(), g.lot_mass_kg(), g.sample_mass_kg(), g.lot_count(),
          g.sample_count()));
    }
    row.groups.push_back({g.diameter_mm(), g.grade_g_t(), g.lot_mass_kg(), g.sample_mass_kg(),
                          g.lot_count(), g.sample_count(), g.simulated_diameter_mm(),
                          std::nullopt});
    if (g.has_delimitation()) {
      const v1::Delimitation& d = g.delimitation();
      if (!(d.ideal_mass_kg() > 0 && d.delimited_mass_kg() >= 0 && d.delimited_count() >= 0 &&
            d.ballistic_count() >= 0 && d.turned_away_at_edges_count() >= 0 &&
            d.turned_away_in_clear_count() >= 0 && d.gained_count() >= 0 &&
            d.fed_mass_kg() >= 0 && std::isfinite(d.fed_mass_kg()))) {
        return absl::InvalidArgumentError(absl::StrFormat(
            "result.groups[%d].delimitation: ideal_mass_kg=%g must be > 0 and "
            "delimited_mass_kg=%g, fed_mass_kg=%g and every count (delimited %d, ballistic %d, "
            "turned away at edges %d, in the clear %d, gained %d) must be >= 0",
            k, d.ideal_mass_kg(), d.delimited_mass_kg(), d.fed_mass_kg(), d.delimited_count(),
            d.ballistic_count(), d.turned_away_at_edges_count(), d.turned_away_in_clear_count(),
            d.gained_count()));
      }
      if (d.delimited_count() != d.ballistic_count() - d.turned_away_at_edges_count() -
                                     d.turned_away_in_clear_count() + d.gained_count()) {
        return absl::InvalidArgumentError(absl::StrFormat(
            "result.groups[%d].delimitation: delimited_count=%d must equal ballistic_count %d - "
            "turned_away_at_edges_count %d - turned_away_in_clear_count %d + gained_count %d",
            k, d.delimited_count(), d.ballistic_count(), d.turned_away_at_edges_count(),
            d.turned_away_in_clear_count(), d.gained_count()));
      }
      row.groups.back().delimitation = FromDelimitation(d);
    }
  }
  // Sorted by name, so a result reads back the same whatever map order the wire used.
  std::map<std::string, double> sorted(result.observables().begin(), result.observables().end());
  row.observables.assign(sorted.begin(), sorted.end());
  return row;
}

v1::JobResult ToJobResult(const db::ResultRow& row) {
  v1::JobResult result;
  result.set_kernel_version(row.kernel_version);
  v1::Diagnostics* d = result.mutable_diagnostics();
  d->set_particles(row.particles);
  d->set_steps(row.steps);
  d->set_time_step_s(row.time_step_s);
  d->set_simulated_time_s(row.simulated_time_s);
  d->set_wall_seconds(row.wall_seconds);
  d->set_obstructed(row.obstructed);
  d->set_overflowed(row.overflowed);
  d->set_held_mass_kg(row.held_mass_kg);
  d->set_mass_balance_ok(row.mass_balance_ok);
  d->set_flowed(row.flowed);
  d->set_static_reached(row.static_reached);
  for (const db::GroupRow& g : row.groups) {
    v1::GroupTally* t = result.add_groups();
    t->set_diameter_mm(g.diameter_mm);
    t->set_grade_g_t(g.grade_g_t);
    t->set_lot_mass_kg(g.lot_mass_kg);
    t->set_lot_count(g.lot_count);
    t->set_sample_mass_kg(g.sample_mass_kg);
    t->set_sample_count(g.sample_count);
    t->set_simulated_diameter_mm(g.simulated_diameter_mm);
    if (g.delimitation) ToDelimitation(*g.delimitation, t->mutable_delimitation());
  }
  for (const auto& [name, value] : row.observables) (*result.mutable_observables())[name] = value;
  return result;
}

void ToSweepStatus(const db::SweepSummary& s, v1::SweepStatus* status) {
  status->set_sweep_id(s.id);
  status->set_name(s.name);
  status->set_scenario(s.scenario);
  status->set_scale(s.scale);
  status->set_jobs(s.jobs);
  status->set_queued(s.queued);
  status->set_leased(s.leased);
  status->set_done(s.done);
  status->set_failed(s.failed);
  status->set_cancelled(s.cancelled_jobs);
  status->set_running_progress(s.running_progress);
  status->set_mean_job_seconds(s.mean_job_seconds);
  status->set_finished(s.finished());
  status->set_created_at(s.created_at);
  for (const std::string& f : s.failures) status->add_failures(f);
}

void ToSweepList(const std::vector<db::SweepSummary>& summaries, v1::ListSweepsResponse* list) {
  for (const db::SweepSummary& s : summaries) ToSweepStatus(s, list->add_sweeps());
}

v1::JobState ToJobState(const std::string& state) {
  if (state == "queued") return v1::QUEUED;
  if (state == "leased") return v1::LEASED;
  if (state == "done") return v1::DONE;
  if (state == "failed") return v1::FAILED;
  if (state == "cancelled") return v1::CANCELLED;
  return v1::JOB_STATE_UNSPECIFIED;
}

void ToExtractionTable(const std::vector<db::ExtractionRow>& rows, v1::ExtractionTable* table) {
  for (const db::ExtractionRow& r : rows) {
    v1::ExtractionCell* c = table->add_cells();
    c->set_parameter(r.parameter);
    c->set_level(r.level);
    c->set_diameter_mm(r.diameter_mm);
    c->set_mean_pct(r.mean_pct);
    c->set_sd_pct(r.sd_pct);
    c->set_n(r.n);
    c->set_lot_count(r.lot_count);
    c->set_sample_count(r.sample_count);
  }
}

void ToDelimitationTable(const std::vector<db::DelimitationPoolRow>& rows,
                         v1::DelimitationTable* table) {
  for (const db::DelimitationPoolRow& r : rows) {
    v1::DelimitationCell* c = table->add_cells();
    c->set_parameter(r.parameter);
    c->set_level(r.level);
    c->set_diameter_mm(r.diameter_mm);
    c->set_delimitation_pct(r.delimitation_pct);
    c->set_retention_pct(r.retention_pct);
    c->set_ballistic_count(r.ballistic_count);
    c->set_delimited_count(r.delimited_count);
    c->set_turned_away_at_edges_count(r.turned_away_at_edges_count);
    c->set_turned_away_in_clear_count(r.turned_away_in_clear_count);
    c->set_gained_count(r.gained_count);
    c->set_n(r.n);
  }
}

void ToBiasTable(const std::vector<db::BiasRow>& rows, v1::BiasTable* table) {
  for (const db::BiasRow& r : rows) {
    v1::BiasRow* b = table->add_rows();
    b->set_parameter(r.parameter);
    b->set_level(r.level);
    b->set_lot_grade_g_t(r.lot_grade_g_t);
    b->set_sample_grade_g_t(r.sample_grade_g_t);
    b->set_bias_mean_pct(r.bias_mean_pct);
    b->set_bias_sd_pct(r.bias_sd_pct);
    b->set_n(r.n);
  }
}

void ToJobList(const std::vector<db::JobRow>& rows, v1::JobList* list) {
  for (const db::JobRow& row : rows) {
    v1::JobRecord* j = list->add_jobs();
    j->set_job_id(row.id);
    j->set_parameter(row.parameter);
    j->set_level(row.level);
    j->set_replicate(row.replicate);
    j->set_state(ToJobState(row.state));
    j->mutable_spec()->ParseFromString(row.spec);
    j->set_attempts(row.attempts);
    j->set_failure(row.failure);
    if (row.result) *j->mutable_result() = ToJobResult(*row.result);
  }
}

void ToLeaseResponse(const std::optional<db::Lease>& lease, double lease_seconds,
                     v1::LeaseResponse* response) {
  response->set_granted(lease.has_value());
  if (!lease) return;
  response->set_job_id(lease->job_id);
  response->set_attempt_token(lease->token);
  response->mutable_spec()->ParseFromString(lease->spec);
  response->set_lease_seconds(lease_seconds);
}

void ToHeartbeatResponse(db::Outcome outcome, v1::HeartbeatResponse* response) {
  response->set_keep_running(outcome == db::Outcome::kAccepted);
  if (outcome != db::Outcome::kAccepted) response->set_reason(db::OutcomeName(outcome));
}

void ToReportResponse(db::Outcome outcome, v1::ReportResponse* response) {
  response->set_accepted(outcome == db::Outcome::kAccepted);
  if (outcome != db::Outcome::kAccepted) response->set_reason(db::OutcomeName(outcome));
}

void ToReturnResponse(db::Outcome outcome, v1::ReturnResponse* response) {
  response->set_accepted(outcome == db::Outcome::kAccepted);
}

absl::StatusOr<dem::scenario::ScenarioRun> ToScenarioRun(const v1::JobSpec& spec, int threads) {
  dem::scenario::ScenarioRun run;
  run.scenario = spec.scenario();
  run.parameters.insert(spec.parameters().begin(), spec.parameters().end());
  absl::StatusOr<dem::scenario::Scale> scale = dem::scenario::ParseScale(spec.scale());
  if (!scale.ok()) return scale.status();
  run.scale = *scale;
  run.model_spec = spec.model_spec();
  run.seed = spec.seed();
  run.threads = threads;
  run.max_particles = spec.max_particles();
  if (!spec.ore_yaml().empty()) {
    absl::StatusOr<dem::scenario::Ore> ore =
        dem::scenario::ParseOre(spec.ore_yaml(), "job.ore_yaml");
    if (!ore.ok()) return ore.status();
    run.ore = *ore;
  }
  return run;
}

v1::JobResult ToJobResult(const dem::scenario::ScenarioOutcome& outcome,
                          const std::string& kernel_version) {
  v1::JobResult result;
  result.set_kernel_version(kernel_version);
  for (const dem::scenario::GroupOutcome& g : outcome.groups) {
    v1::GroupTally* t = result.add_groups();
    t->set_diameter_mm(g.diameter_mm);
    t->set_simulated_diameter_mm(g.simulated_diameter_mm);
    t->set_grade_g_t(g.grade_g_t);
    t->set_lot_mass_kg(g.lot_mass_kg);
    t->set_lot_count(g.lot_count);
    t->set_sample_mass_kg(g.sample_mass_kg);
    t->set_sample_count(g.sample_count);
    if (g.delimitation) ToDelimitation(*g.delimitation, t->mutable_delimitation());
  }
  for (const auto& [name, value] : outcome.observables)
    (*result.mutable_observables())[name] = value;
  v1::Diagnostics* d = result.mutable_diagnostics();
  d->set_particles(outcome.particles);
  d->set_steps(outcome.steps);
  d->set_time_step_s(outcome.time_step_s);
  d->set_simulated_time_s(outcome.simulated_time_s);
  d->set_wall_seconds(outcome.wall_seconds);
  d->set_obstructed(outcome.obstructed);
  d->set_overflowed(outcome.overflowed);
  d->set_held_mass_kg(outcome.held_mass_kg);
  d->set_mass_balance_ok(outcome.mass_balance_ok);
  d->set_flowed(outcome.flowed);
  d->set_static_reached(outcome.static_reached);
  return result;
}

dem::scenario::ScenarioOutcome ToScenarioOutcome(const v1::JobResult& result) {
  dem::scenario::ScenarioOutcome out;
  for (const v1::GroupTally& t : result.groups()) {
    dem::scenario::GroupOutcome g;
    g.diameter_mm = t.diameter_mm();
    g.simulated_diameter_mm = t.simulated_diameter_mm();
    g.grade_g_t = t.grade_g_t();
    g.lot_mass_kg = t.lot_mass_kg();
    g.lot_count = t.lot_count();
    g.sample_mass_kg = t.sample_mass_kg();
    g.sample_count = t.sample_count();
    if (t.has_delimitation()) g.delimitation = FromDelimitation(t.delimitation());
    out.groups.push_back(g);
  }
  out.observables.insert(result.observables().begin(), result.observables().end());
  const v1::Diagnostics& d = result.diagnostics();
  out.particles = d.particles();
  out.steps = d.steps();
  out.time_step_s = d.time_step_s();
  out.simulated_time_s = d.simulated_time_s();
  out.wall_seconds = d.wall_seconds();
  out.obstructed = d.obstructed();
  out.overflowed = d.overflowed();
  out.held_mass_kg = d.held_mass_kg();
  out.mass_balance_ok = d.mass_balance_ok();
  out.flowed = d.flowed();
  out.static_reached = d.static_reached();
  return out;
}

v1::ReportRequest ToReportRequest(int64_t job_id, const std::string& attempt_token,
                                  const absl::StatusOr<v1::JobResult>& result) {
  v1::ReportRequest report;
  report.set_job_id(job_id);
  report.set_attempt_token(attempt_token);
  if (result.ok()) {
    *report.mutable_result() = *result;
  } else {
    report.set_failed(true);
    report.set_failure(result.status().ToString());
  }
  return report;
}

}  // namespace crosscut
