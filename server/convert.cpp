#include "server/convert.h"

#include "absl/strings/str_format.h"

namespace crosscut {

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
            d.turned_away_in_clear_count() >= 0 && d.gained_count() >= 0)) {
        return absl::InvalidArgumentError(absl::StrFormat(
            "result.groups[%d].delimitation: ideal_mass_kg=%g must be > 0 and "
            "delimited_mass_kg=%g and every count (delimited %d, ballistic %d, turned away at "
            "edges %d, in the clear %d, gained %d) must be >= 0",
            k, d.ideal_mass_kg(), d.delimited_mass_kg(), d.delimited_count(), d.ballistic_count(),
            d.turned_away_at_edges_count(), d.turned_away_in_clear_count(), d.gained_count()));
      }
      if (d.delimited_count() != d.ballistic_count() - d.turned_away_at_edges_count() -
                                     d.turned_away_in_clear_count() + d.gained_count()) {
        return absl::InvalidArgumentError(absl::StrFormat(
            "result.groups[%d].delimitation: delimited_count=%d must equal ballistic_count %d - "
            "turned_away_at_edges_count %d - turned_away_in_clear_count %d + gained_count %d",
            k, d.delimited_count(), d.ballistic_count(), d.turned_away_at_edges_count(),
            d.turned_away_in_clear_count(), d.gained_count()));
      }
      row.groups.back().delimitation = db::DelimitationRow{
          d.ideal_mass_kg(),   d.delimited_mass_kg(),          d.delimited_count(),
          d.ballistic_count(), d.turned_away_at_edges_count(), d.turned_away_in_clear_count(),
          d.gained_count()};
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
    if (g.delimitation) {
      v1::Delimitation* d = t->mutable_delimitation();
      d->set_ideal_mass_kg(g.delimitation->ideal_mass_kg);
      d->set_delimited_mass_kg(g.delimitation->delimited_mass_kg);
      d->set_delimited_count(g.delimitation->delimited_count);
      d->set_ballistic_count(g.delimitation->ballistic_count);
      d->set_turned_away_at_edges_count(g.delimitation->turned_away_at_edges_count);
      d->set_turned_away_in_clear_count(g.delimitation->turned_away_in_clear_count);
      d->set_gained_count(g.delimitation->gained_count);
    }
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

v1::JobState ToJobState(const std::string& state) {
  if (state == "queued") return v1::QUEUED;
  if (state == "leased") return v1::LEASED;
  if (state == "done") return v1::DONE;
  if (state == "failed") return v1::FAILED;
  if (state == "cancelled") return v1::CANCELLED;
  return v1::JOB_STATE_UNSPECIFIED;
}

}  // namespace crosscut
