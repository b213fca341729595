#include "worker/job_runner.h"

#include "dem/scenarios/catalog.h"

namespace crosscut {

absl::StatusOr<v1::JobResult> RunJob(const v1::JobSpec& spec, int threads,
                                     const std::function<void(double)>& progress) {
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
    absl::StatusOr<dem::scenario::Ore> ore = dem::scenario::ParseOre(spec.ore_yaml(), "job.ore_yaml");
    if (!ore.ok()) return ore.status();
    run.ore = *ore;
  }
  absl::StatusOr<dem::scenario::ScenarioOutcome> outcome =
      dem::scenario::RunScenario(run, progress);
  if (!outcome.ok()) return outcome.status();
  v1::JobResult result;
  result.set_kernel_version(dem::scenario::KernelVersion());
  for (const dem::scenario::GroupOutcome& g : outcome->groups) {
    v1::GroupTally* t = result.add_groups();
    t->set_diameter_mm(g.diameter_mm);
    t->set_simulated_diameter_mm(g.simulated_diameter_mm);
    t->set_grade_g_t(g.grade_g_t);
    t->set_lot_mass_kg(g.lot_mass_kg);
    t->set_lot_count(g.lot_count);
    t->set_sample_mass_kg(g.sample_mass_kg);
    t->set_sample_count(g.sample_count);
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
  for (const auto& [name, value] : outcome->observables)
    (*result.mutable_observables())[name] = value;
  v1::Diagnostics* d = result.mutable_diagnostics();
  d->set_particles(outcome->particles);
  d->set_steps(outcome->steps);
  d->set_time_step_s(outcome->time_step_s);
  d->set_simulated_time_s(outcome->simulated_time_s);
  d->set_wall_seconds(outcome->wall_seconds);
  d->set_obstructed(outcome->obstructed);
  d->set_overflowed(outcome->overflowed);
  d->set_held_mass_kg(outcome->held_mass_kg);
  d->set_mass_balance_ok(outcome->mass_balance_ok);
  d->set_flowed(outcome->flowed);
  d->set_static_reached(outcome->static_reached);
  return result;
}

}  // namespace crosscut
