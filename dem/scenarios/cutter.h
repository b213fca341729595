#pragma once
// The belt-fed cross-stream cutter of the paper (section 2): a belt carries the ore to
// its head, a flap turns the stream down, and a straight-path cutter crosses the falling
// stream once at constant speed, collecting its increment into a receptacle. The run
// returns per size group what crossed the cutter plane during the cut (the lot) and
// what ended in the cutter (the sample), paper Eq. 1, the absolute extraction against
// the ideal increment Q W / V, the grade bias of paper Table 8, obstruction and
// overflow flags, and a mass balance over every inserted particle.
// Geometry and every assumption the paper does not state: docs/cutter.md.
#include <functional>
#include <stop_token>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "dem/io/vtk_format.h"
#include "dem/scenarios/common.h"

namespace dem::scenario {

struct CutterParams {
  // The five parameters the paper sweeps (its Table 2), with its baseline.
  double aperture_mm = 60.0;       // A, distance between the lips' inner edges
  double edge_angle_deg = 70.0;    // the lips' outer faces against the horizontal
  double cutter_angle_deg = 60.0;  // the inclined bottom that drains the sample
  double velocity_cm_s = 45.0;     // Vmax, constant while the aperture is over the stream
  double feed_t_h = 73.0;          // solids feed rate of the plant stream

  // Plant assumptions (docs/cutter.md), for the full stream.
  double belt_speed_m_s = 1.2;
  double stream_width_m = 0.5;    // width of the load on the belt (650 mm belt)
  double drop_height_m = 0.35;    // belt surface above the cutter's lip plane
  double flap_distance_m = 0.10;  // head of the belt to the flap's top edge
  double flap_angle_deg = 70.0;   // flap plate against the horizontal
  double flap_length_m = 0.25;
  double cutter_depth_m = 0.10;     // lip plane to the bottom's high end
  double lip_face_length_m = 0.08;  // slant length of each lip's outer face
  double cutter_margin_m = 0.03;    // cutter length beyond the stream at each end
  double outlet_height_m = 0.0;     // opening under the low end wall; 0 = max(4 d_max, 40 mm),
                                     // at most 80 % of the depth there
  double acceleration_m_s2 = 4.5;   // cutter start and stop
  // Increments in the composite sample: the cutter crosses the stream this many times,
  // reversing after each stroke as a reversing sampler does, into the same receptacle.
  // Each crossing adds one increment's particles at a fraction of a run's cost.
  int cuts = 1;
  // The stopping rule (`sim cutter --until-se`): with either set, the cutter keeps striking
  // until every group's SE of that estimator (of both, if both are set) is at most this many
  // percent, taking at least max(cuts, 3) strokes (the stroke jackknife needs 3) and at most
  // max_cuts. 0 = off: exactly `cuts` strokes.
  double until_fse_free_se_pct = 0.0;
  double until_eq1_se_pct = 0.0;
  int max_cuts = 50;
  double drain_time_s = 0.0;        // longest wait after the cut for the sample to drain;
                                    // 0 = the preset's (smoke 0.3 s, otherwise 1 s)

  // Simulated stream: the scale preset narrows it (keeping the mass flux per unit width);
  // a positive value overrides the preset.
  Scale scale = Scale::kStandard;
  double simulated_width_m = 0.0;
  // Every particle diameter and the aperture times this (so aperture / largest diameter
  // is kept); 0 = the preset's (smoke 4, standard 2, paper 1).
  double particle_scale = 0.0;

  OreModel ore{.steps_per_stage = kStreamStepsPerStage};
  uint64_t seed = 1;
  int threads = 0;  // 0 = all cores
  std::stop_token stop;  // as ScenarioRun::stop
  int64_t max_particles = 0;  // most particles alive at once; 0 = no cap
  // Optional ParaView output: particle and wall .vtu files and a .pvd series.
  std::string vtk_directory;
  double vtk_interval_s = 0.02;
  VtkFormat vtk_format = VtkFormat::kAscii;
};

struct GroupTally {
  double ore_diameter_mm = 0.0;        // the group as the ore lists it
  double simulated_diameter_mm = 0.0;  // what the preset simulated (x particle_scale)
  double particle_mass_kg = 0.0;
  double grade_g_t = 0.0;
  int64_t inserted_count = 0;
  int64_t lot_count = 0;          // crossed the lip plane (downwards, first time) during the cut
  int64_t sample_count = 0;       // ended in the cutter or its receptacle
  // Gy's delimited increment: passed the lip plane between the lips (centre inside).
  int64_t delimited_count = 0;
  // What decided delimitation at the mouth: delimited = ballistic - turned away + gained.
  // Ballistic: heading between the lips in free fall from 2 d_max above them (the ideal
  // delimitation, what Gy's rule of the centre of gravity takes). Turned away: heading in
  // but never passed between the lips, split by where it was heading: within one radius
  // of an edge (it struck the edge) or clear of both (something above the slot turned it:
  // a rebound, a cluster, a bridge). Gained: heading outside but passed in all the same.
  int64_t ballistic_count = 0;
  int64_t turned_away_at_edges_count = 0;
  int64_t turned_away_in_clear_count = 0;
  int64_t gained_count = 0;
  int64_t sample_held_count = 0;  // part of the sample at rest in the cutter body at the end
  int64_t reject_count = 0;       // fell past the cutter
  int64_t left_count = 0;         // left the domain elsewhere (spilled over the belt or flap)
  int64_t in_flight_count = 0;    // still in the domain at the end, outside the cutter
  int64_t on_lips_count = 0;      // part of in-flight: resting on the lips or bridging the slot
  double lot_mass_kg = 0.0, sample_mass_kg = 0.0;
  double ideal_mass_kg = 0.0;  // the group's share of the ideal increment, Q_i W / V
  double lot_percent = 0.0, sample_percent = 0.0;
  double extraction_pct = 0.0;           // paper Eq. 1
  // Its delete-one-stroke jackknife SE: the spread between the composite's increments, so one
  // run of several strokes has an SE of its own. NaN with fewer than 3 strokes.
  double extraction_se_pct = 0.0;
  double absolute_extraction_pct = 0.0;  // sample mass / (Q_i W / V)
  // absolute = delimitation x retention: how much of the ideal increment passed between
  // the lips, and how much of that the cutter kept (the rest bounced or spilled out).
  double delimitation_pct = 0.0;  // delimited mass / (Q_i W / V)
  double retention_pct = 0.0;     // sample mass / delimited mass; NaN when none delimited
  // Eq. 1 on an ideally mixed increment, from the mouth's account: the fundamental sampling
  // error removed (dem/scenarios/fse_free.h). NaN when no particle of the group headed
  // between the lips. Its SE is the larger of the fates' counting error given the ballistic
  // counts and (3 strokes or more) the delete-one-stroke jackknife.
  double fse_free_extraction_pct = 0.0, fse_free_extraction_se_pct = 0.0;
  double fse_free_counting_se_pct = 0.0, fse_free_stroke_se_pct = 0.0;
};

struct CutterResult {
  std::vector<GroupTally> groups;
  double lot_mass_kg = 0.0, sample_mass_kg = 0.0;
  double ideal_increment_kg = 0.0;  // Q W / V of the simulated stream
  double lot_grade_g_t = 0.0, sample_grade_g_t = 0.0;
  double grade_bias_pct = 0.0;  // (sample - lot) / lot
  // Obstructed: more than 5 % of the ideal increment held in the cutter body or on its lips
  // at the end, or on average more than 2 % of it riding on the lips / bridging the slot
  // during the cut (one particle bouncing off a lip is not an obstruction; an arch is).
  // Overflowed: the settled fill reached one largest diameter below the lip plane.
  bool obstructed = false, overflowed = false;
  double held_mass_kg = 0.0;  // sample left in the cutter body plus material on the lips
  double held_in_cutter_kg = 0.0, held_on_lips_kg = 0.0;  // at rest at the end of the run
  double draining_kg = 0.0;           // sample still sliding down the cutter when the run ended
  double peak_held_on_lips_kg = 0.0;  // most material riding on the lips during the cut
  double mean_held_on_lips_kg = 0.0;  // its time average over the cut
  bool mass_balance_ok = false;
  std::string mass_balance_note;
  // What the run simulated and how.
  std::vector<std::string> preset_changes;
  std::vector<std::string> run_notes;  // what the run adapted on its own, and why
  double simulated_width_m = 0.0, simulated_feed_kg_s = 0.0;
  double stream_x_min_m = 0.0, stream_x_max_m = 0.0;  // 0.5 % and 99.5 % of the stream
  double cut_start_s = 0.0, cut_end_s = 0.0;  // first window's start, last window's end
  int cuts = 1;                                // increments in the composite sample
  // Why the strokes ended: the count asked for, or the stopping rule's verdict; and the
  // rule's check after each stroke (the largest SE over the groups, and whose).
  std::string stop_reason;
  struct StoppingCheck {
    int strokes = 0;
    double largest_se_pct = 0.0;  // +inf where a group's SE is not yet estimable
    double group_ore_diameter_mm = 0.0;
    std::string estimator;  // "fse_free" or "eq1"
  };
  std::vector<StoppingCheck> stopping_checks;
  double lot_window_s = 0.0;                   // the cut windows' total duration
  double stream_speed_m_s = 0.0;  // mean vertical speed at the lip plane
  int64_t particles_inserted = 0, steps = 0, peak_particles = 0;
  double time_step_s = 0.0, simulated_time_s = 0.0, wall_seconds = 0.0;
  std::string model_spec;
  std::vector<std::string> files_written;
};

// One size group over replicate runs, from their summed tallies. For a group of a few
// particles a run, these are the figures to read: a mean of the runs' ratios swings by 50 %
// on one particle, and a run that delimited none of the group has no retention at all.
struct PooledGroupTally {
  double ore_diameter_mm = 0.0, simulated_diameter_mm = 0.0;
  int64_t lot_count = 0, delimited_count = 0, sample_count = 0;
  int64_t ballistic_count = 0, turned_away_at_edges_count = 0, turned_away_in_clear_count = 0,
          gained_count = 0;  // the mouth's account, as in GroupTally
  double lot_mass_kg = 0.0, sample_mass_kg = 0.0;
  double extraction_pct = 0.0;  // paper Eq. 1 of the summed lot and sample
  // its delete-one-run jackknife SE; NaN with fewer than 3 runs or where a leave-one-out
  // pool holds none of the group in its lot
  double extraction_jackknife_se_pct = 0.0;
  // summed sample / summed delimited; NaN when no run delimited a particle of the group
  double retention_pct = 0.0;
  // Eq. 1 without the fundamental sampling error, of the summed counts, with its counting
  // SE and its between-run (delete-one-run jackknife) SE; NaN where undefined (no ballistic
  // particle; the jackknife with fewer than 3 runs).
  double fse_free_extraction_pct = 0.0, fse_free_extraction_se_pct = 0.0;
  double fse_free_extraction_jackknife_se_pct = 0.0;
};
// Runs must share one size distribution (same groups in the same order); empty gives empty.
absl::StatusOr<std::vector<PooledGroupTally>> PoolCutterRuns(
    const std::vector<CutterResult>& runs);

// What a run simulates of the plant stream, from the scale preset and its overrides.
struct CutterPreset {
  double particle_scale = 1.0;         // on every diameter and on the aperture
  double aperture_mm = 0.0;            // simulated
  double largest_diameter_mm = 0.0;    // simulated
  double simulated_width_m = 0.0;
  double simulated_feed_kg_s = 0.0;    // at the plant's mass flux per unit stream width
};
CutterPreset ResolveCutterPreset(const CutterParams& params);

// The stopping rule (CutterParams::until_*): whether it is on, the fewest strokes a run
// takes, and how many it plans (max_cuts with the rule on, else cuts).
bool StoppingRuleOn(const CutterParams& p);
int MinimumStrokes(const CutterParams& p);
int PlannedStrokes(const CutterParams& p);

// Checks every parameter (name, value and allowed range in the error).
absl::Status ValidateCutter(const CutterParams& params);
// Runs the scenario; `progress` (may be empty) receives the completed fraction.
absl::StatusOr<CutterResult> RunCutter(const CutterParams& params,
                                       const std::function<void(double)>& progress);

}  // namespace dem::scenario
