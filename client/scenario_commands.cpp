#include "client/scenario_commands.h"

#include <iostream>
#include <limits>
#include <map>

#include "client/format_option.h"
#include "client/progress_bar.h"
#include "client/summary_stats.h"
#include "dem/scenarios/ore.h"
#include "fmt/format.h"
#include "spdlog/spdlog.h"

namespace crosscut {

void AddSeedOption(CLI::App* app, uint64_t* seed, const std::string& help) {
  // As a sweep spec's seeds.first: CLI11 would read -1 into an unsigned seed as 2^64 - 1.
  app->add_option("--seed", *seed, help + " (1 to 2^40)")
      ->check(CLI::Range(int64_t{1}, int64_t{1} << 40))
      ->capture_default_str();
}

void AddOreOptions(CLI::App* app, dem::scenario::OreModel& ore) {
  // Declared first: CLI11 applies options in declaration order, so --model and --density
  // given beside --ore override the file's.
  app->add_option_function<std::string>(
         "--ore",
         [&ore](const std::string& file) {
           absl::StatusOr<dem::scenario::Ore> parsed = dem::scenario::LoadOreFile(file);
           if (!parsed.ok()) throw CLI::ValidationError("--ore", std::string(parsed.status().message()));
           dem::scenario::ApplyOre(*parsed, &ore, false);
         },
         "ore file: size groups, mass fractions, grades, density (docs/ores.md; default: the "
         "paper's, data/ores/paper.yaml)")
      ->type_name("FILE");
  app->add_option("--model", ore.model_spec,
                  "contact model: a named model (paper, paper-solution-1..3) or a spec (crosscut "
                  "effects)")
      ->default_str("paper");
  app->add_option("--rolling", ore.rolling_friction,
                  "rolling friction coefficient mu_r, - (default: the model's; paper: 0.69)");
  app->add_option("--sliding", ore.sliding_friction,
                  "particle-particle sliding friction mu_s, - (default: the model's; paper: 0.90)");
  app->add_option("--adhesion", ore.attractive_force,
                  "attractive force f, in weights of the lighter particle, - (default: the "
                  "model's; paper: 0.58)");
  app->add_option("--wall-friction", ore.wall_friction,
                  "particle-boundary friction, - (paper: 0.5)")
      ->capture_default_str();
  app->add_option("--particle-youngs", ore.particle_youngs,
                  "particle Young's modulus, Pa (paper: 1e7)")
      ->capture_default_str();
  app->add_option("--density", ore.density, "particle density, kg/m^3 (paper: 2830)")
      ->capture_default_str();
  app->add_option("--steps-per-stage", ore.steps_per_stage,
                  "time steps per resolved contact stage N, dt = t_resolved / N (whole, >= 4; "
                  "docs/physics.md)")
      ->capture_default_str();
}

void AddScenarioOutputOptions(CLI::App* app, std::string& vtk_directory, double& vtk_interval_s,
                              dem::VtkFormat& vtk_format, dem::scenario::OreModel& ore,
                              Format* format) {
  app->add_option("--vtk", vtk_directory,
                  "write ParaView snapshots (particles.pvd, walls.pvd) here");
  app->add_option("--vtk-interval", vtk_interval_s, "time between snapshots, s")
      ->capture_default_str();
  static const std::map<std::string, dem::VtkFormat> kVtkFormats = {
      {"ascii", dem::VtkFormat::kAscii}, {"binary", dem::VtkFormat::kBinary}};
  app->add_option("--vtk-format", vtk_format,
                  "ascii, or binary (base64: smaller, and faster to load) for large runs")
      ->transform(CLI::CheckedTransformer(kVtkFormats, CLI::ignore_case).description(""))
      ->type_name("ascii|binary")
      ->default_str("ascii");
  AddOreOptions(app, ore);
  AddFormatOption(app, format);
}

void AddCutterOptions(CLI::App* app, CutterCommand& c) {
  dem::scenario::CutterParams& p = c.params;
  app->add_option("--aperture", p.aperture_mm, "cutter aperture A, mm")->capture_default_str();
  app->add_option("--edge-angle", p.edge_angle_deg, "cutter edge angle (lips' outer faces), deg")
      ->capture_default_str();
  app->add_option("--cutter-angle", p.cutter_angle_deg, "cutter angle (inclined bottom), deg")
      ->capture_default_str();
  app->add_option("--velocity", p.velocity_cm_s, "cutter speed Vmax, cm/s")->capture_default_str();
  app->add_option("--feed", p.feed_t_h, "solids feed rate of the plant stream, t/h")
      ->capture_default_str();
  app->add_option("--scale", c.scale,
                  "smoke (8 to 30 s on one core, diameters x 4), standard (94 s a stroke on 2 "
                  "threads, diameters x 2) or paper (the paper's sizes: about 20 min a stroke)")
      ->check(CLI::IsMember({"smoke", "standard", "paper"}))
      ->capture_default_str();
  AddSeedOption(app, &p.seed, "random seed of the feed");
  app->add_option("--replicates", c.replicates,
                  "runs with seeds seed, seed+1, ...; prints mean and sd per group and the bias "
                  "with a 95 % CI")
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  app->add_option("--threads", p.threads, "TBB threads (0 = all cores)")->capture_default_str();
  app->add_option("--belt-speed", p.belt_speed_m_s, "belt speed, m/s (assumption)")
      ->capture_default_str();
  app->add_option("--stream-width", p.stream_width_m,
                  "width of the load on the belt, m (assumption)")
      ->capture_default_str();
  app->add_option("--simulated-width", p.simulated_width_m,
                  "simulate this much of the stream width, m (0 = the preset's)")
      ->capture_default_str();
  app->add_option(
         "--particle-scale", p.particle_scale,
         "multiply particle diameters and the aperture by this (0 = the preset's: smoke 4, standard 2, "
         "paper 1; 1 runs the paper's sizes)")
      ->capture_default_str();
  app->add_option("--belt-friction", p.ore.belt_friction, "particle-belt friction, - (paper: 0.7)")
      ->capture_default_str();
  app->add_option("--drop-height", p.drop_height_m,
                  "belt surface above the lip plane, m (assumption)")
      ->capture_default_str();
  app->add_option("--flap-angle", p.flap_angle_deg, "flap against the horizontal, deg (assumption)")
      ->capture_default_str();
  app->add_option("--cutter-depth", p.cutter_depth_m,
                  "lip plane to the bottom's high end, m (assumption)")
      ->capture_default_str();
  app->add_option("--outlet-height", p.outlet_height_m, "opening under the low end wall into the receptacle, m (0 = max(4 d_max, 40 mm), at most 80 % of the depth there)")
      ->capture_default_str();
  app->add_option("--acceleration", p.acceleration_m_s2,
                  "cutter acceleration and deceleration, m/s^2")
      ->capture_default_str();
  app->add_option("--cuts", p.cuts,
                  "strokes across the stream, reversing after each: increments in one "
                  "composite sample (each adds its particles to the counts at a fraction of a "
                  "run's cost)")
      ->check(CLI::Range(1, 50))
      ->capture_default_str();
  app->add_option("--until-se", c.until_se_pct,
                  "keep striking until every size group's SE is at most this, % (at least "
                  "max(--cuts, 3) strokes, at most --max-cuts); says how many it took and why "
                  "it stopped")
      ->check(CLI::Range(0.0, 100.0));
  app->add_option("--until-se-of", c.until_se_of,
                  "the estimator whose SE --until-se bounds: fse_free (Eq. 1 without the "
                  "fundamental sampling error), eq1 (paper Eq. 1, stroke jackknife) or both")
      ->check(CLI::IsMember({"fse_free", "eq1", "both"}))
      ->capture_default_str();
  app->add_option("--max-cuts", p.max_cuts, "most strokes --until-se may take")
      ->check(CLI::Range(3, 50))
      ->capture_default_str();
  app->add_option("--drain-time", p.drain_time_s,
                  "longest wait after the cut, s (0 = the preset's)")
      ->capture_default_str();
  AddScenarioOutputOptions(app, p.vtk_directory, p.vtk_interval_s, p.vtk_format, p.ore, &c.format);
}

namespace {

std::string FewParticlesNote(int64_t lot_count) {
  return lot_count < kFewParticles ? fmt::format("few: {} < {} lot particles", lot_count, kFewParticles)
                                   : std::string();
}

std::string OreLine(const dem::scenario::OreModel& ore) {
  return fmt::format("ore: {}, {} size groups, {} kg/m^3, grades in {}\n", ore.ore_name,
                     ore.groups.size(), ore.density, ore.grade_unit);
}

std::string StoppingChecksJson(const dem::scenario::CutterResult& r) {
  std::string out;
  for (const auto& c : r.stopping_checks) {
    out += fmt::format("{}{{\"strokes\": {}, \"largest_se_pct\": {}, \"estimator\": \"{}\", "
                       "\"ore_diameter_mm\": {}}}",
                       out.empty() ? "" : ", ", c.strokes, JsonNumber(c.largest_se_pct),
                       c.estimator, c.group_ore_diameter_mm);
  }
  return out;
}

void PrintCutterJson(const dem::scenario::CutterParams& p, const dem::scenario::CutterResult& r) {
  std::string out = "{\n";
  out += fmt::format(
      "  \"scenario\": \"cutter\",\n  \"scale\": \"{}\",\n  \"seed\": {},\n  \"aperture_mm\": {},\n"
      "  \"edge_angle_deg\": {},\n  \"cutter_angle_deg\": {},\n  \"velocity_cm_s\": {},\n  "
      "\"feed_t_h\": {},\n",
      dem::scenario::ScaleName(p.scale), p.seed, p.aperture_mm, p.edge_angle_deg,
      p.cutter_angle_deg, p.velocity_cm_s, p.feed_t_h);
  out += "  \"groups\": [\n";
  for (size_t g = 0; g < r.groups.size(); ++g) {
    const auto& t = r.groups[g];
    out += fmt::format(
        "    {{\"ore_diameter_mm\": {}, \"simulated_diameter_mm\": {}, \"lot_mass_kg\": {}, \"lot_count\": {}, \"sample_mass_kg\": "
        "{}, "
        "\"sample_count\": {}, \"lot_pct\": {}, \"sample_pct\": {}, \"extraction_pct\": {}, "
        "\"extraction_se_pct\": {}, "
        "\"fse_free_extraction_pct\": {}, \"fse_free_extraction_se_pct\": {}, "
        "\"fse_free_counting_se_pct\": {}, \"fse_free_stroke_se_pct\": {}, "
        "\"absolute_extraction_pct\": {}, \"delimited_count\": {}, \"delimitation_pct\": {}, "
        "\"retention_pct\": {}, \"ballistic_count\": {}, \"turned_away_at_edges_count\": {}, "
        "\"turned_away_in_clear_count\": {}, \"gained_count\": {}, "
        "\"grade_g_t\": {}, \"inserted_count\": {}, "
        "\"reject_count\": {}, "
        "\"left_count\": {}, \"in_flight_count\": {}, \"held_in_cutter_count\": {}, "
        "\"on_lips_count\": {}}}{}\n",
        t.ore_diameter_mm, t.simulated_diameter_mm, JsonNumber(t.lot_mass_kg), t.lot_count, JsonNumber(t.sample_mass_kg), t.sample_count,
        JsonNumber(t.lot_percent), JsonNumber(t.sample_percent), JsonNumber(t.extraction_pct),
        JsonNumber(t.extraction_se_pct), JsonNumber(t.fse_free_extraction_pct),
        JsonNumber(t.fse_free_extraction_se_pct), JsonNumber(t.fse_free_counting_se_pct),
        JsonNumber(t.fse_free_stroke_se_pct),
        JsonNumber(t.absolute_extraction_pct), t.delimited_count, JsonNumber(t.delimitation_pct),
        JsonNumber(t.retention_pct), t.ballistic_count, t.turned_away_at_edges_count,
        t.turned_away_in_clear_count, t.gained_count, t.grade_g_t, t.inserted_count, t.reject_count,
        t.left_count, t.in_flight_count, t.sample_held_count, t.on_lips_count,
        g + 1 < r.groups.size() ? "," : "");
  }
  out += "  ],\n";
  out += fmt::format(
      "  \"lot_mass_kg\": {},\n  \"sample_mass_kg\": {},\n  \"ideal_increment_kg\": {},\n"
      "  \"lot_grade_g_t\": {},\n  \"sample_grade_g_t\": {},\n  \"grade_bias_pct\": {},\n"
      "  \"obstructed\": {},\n  \"overflowed\": {},\n  \"held_mass_kg\": {},\n  "
      "\"held_in_cutter_kg\": {},\n"
      "  \"held_on_lips_kg\": {},\n  \"draining_kg\": {},\n  \"peak_held_on_lips_kg\": {},\n  "
      "\"mean_held_on_lips_kg\": {},\n  \"mass_balance_ok\": {},\n  \"mass_balance_note\": "
      "\"{}\",\n"
      "  \"simulated_width_m\": {},\n  \"simulated_feed_kg_s\": {},\n  \"stream_x_min_m\": {},\n"
      "  \"stream_x_max_m\": {},\n  \"stream_speed_m_s\": {},\n  \"cut_start_s\": {},\n  "
      "\"cut_end_s\": {},\n  \"cuts\": {},\n  \"stop_reason\": \"{}\",\n  \"stopping_checks\": [{}],\n"
      "  \"lot_window_s\": {},\n"
      "  \"particles_inserted\": {},\n  \"peak_particles\": {},\n  \"steps\": {},\n  "
      "\"time_step_s\": {},\n"
      "  \"simulated_time_s\": {},\n  \"wall_seconds\": {},\n  \"model\": \"{}\",\n"
      "  \"ore\": \"{}\",\n  \"grade_unit\": \"{}\"\n}}\n",
      JsonNumber(r.lot_mass_kg), JsonNumber(r.sample_mass_kg), JsonNumber(r.ideal_increment_kg),
      JsonNumber(r.lot_grade_g_t), JsonNumber(r.sample_grade_g_t), JsonNumber(r.grade_bias_pct), r.obstructed,
      r.overflowed, JsonNumber(r.held_mass_kg), JsonNumber(r.held_in_cutter_kg), JsonNumber(r.held_on_lips_kg),
      JsonNumber(r.draining_kg), JsonNumber(r.peak_held_on_lips_kg), JsonNumber(r.mean_held_on_lips_kg),
      r.mass_balance_ok, r.mass_balance_note, r.simulated_width_m, r.simulated_feed_kg_s,
      r.stream_x_min_m, r.stream_x_max_m, r.stream_speed_m_s, r.cut_start_s, r.cut_end_s,
      r.cuts, JsonEscape(r.stop_reason), StoppingChecksJson(r), r.lot_window_s,
      r.particles_inserted, r.peak_particles, r.steps, r.time_step_s, r.simulated_time_s,
      r.wall_seconds, r.model_spec, JsonEscape(p.ore.ore_name), JsonEscape(p.ore.grade_unit));
  std::cout << out;
}

// How many strokes the run took and why; with a stopping rule, its check after each.
void PrintStrokes(const dem::scenario::CutterResult& r) {
  std::cout << "\nstrokes: " << r.cuts << ": " << r.stop_reason << "\n";
  if (r.cuts < 3)
    std::cout << "extraction_se_pct needs 3 strokes or more (the spread between them); "
                 "fse_free_se_pct is the counting SE alone\n";
  for (const auto& check : r.stopping_checks) {
    std::cout << fmt::format("  check after {} strokes: largest SE {:.2f} % ({}, {:g} mm group)\n",
                             check.strokes, check.largest_se_pct, check.estimator,
                             check.group_ore_diameter_mm);
  }
}

int PrintReplicates(const CutterCommand& c, const std::vector<dem::scenario::CutterResult>& runs) {
  const size_t n_groups = runs.front().groups.size();
  Table per_run;
  per_run.columns = {"seed",     "cuts",       "sample_kg", "ideal_kg",        "grade_bias_pct",
                     "obstructed", "overflowed", "held_kg",   "mass_balance_ok", "wall_s"};
  for (size_t k = 0; k < runs.size(); ++k) {
    const auto& r = runs[k];
    per_run.rows.push_back({static_cast<int64_t>(c.params.seed + k), static_cast<int64_t>(r.cuts),
                            r.sample_mass_kg,
                            r.ideal_increment_kg, r.grade_bias_pct,
                            std::string(r.obstructed ? "yes" : "no"),
                            std::string(r.overflowed ? "yes" : "no"), r.held_mass_kg,
                            r.mass_balance_ok, r.wall_seconds});
  }
  Table groups;
  groups.text_digits = 4;  // a few particles' counts support no more
  groups.columns = {"ore_size_mm",
                    "simulated_size_mm",
                    "n",
                    "lot_pct",
                    "sample_pct",
                    "extraction_pct_mean",
                    "extraction_pct_sd",
                    "extraction_pct_se",
                    "absolute_pct_mean",
                    "absolute_pct_sd",
                    "sample_count_mean",
                    "delimitation_pct_mean",
                    "lot_count_total",
                    "delimited_count_total",
                    "sample_count_total",
                    "pooled_extraction_pct",
                    "pooled_extraction_jackknife_se_pct",
                    "pooled_retention_pct",
                    "ballistic_count_total",
                    "fse_free_pct",
                    "fse_free_counting_se_pct",
                    "fse_free_jackknife_se_pct",
                    "note"};
  absl::StatusOr<std::vector<dem::scenario::PooledGroupTally>> pooled =
      dem::scenario::PoolCutterRuns(runs);
  if (!pooled.ok()) {
    std::cerr << "sim cutter: " << pooled.status().message() << "\n";
    return 1;
  }
  for (size_t g = 0; g < n_groups; ++g) {
    std::vector<double> lot, sample, extraction, absolute, count, delimitation;
    for (const auto& r : runs) {
      const auto& t = r.groups[g];
      lot.push_back(t.lot_percent);
      sample.push_back(t.sample_percent);
      // A run whose lot held none of the group has no Eq. 1 for it (the results database's
      // tables leave it out too), not 0 %: counted as 0 it drags a coarse group's mean down.
      if (t.lot_count > 0) extraction.push_back(t.extraction_pct);
      absolute.push_back(t.absolute_extraction_pct);
      count.push_back(static_cast<double>(t.sample_count));
      delimitation.push_back(t.delimitation_pct);
    }
    const dem::scenario::PooledGroupTally& p = (*pooled)[g];
    const MeanSd e = Summarise(extraction), a = Summarise(absolute);
    const double n_e = static_cast<double>(extraction.size());
    groups.rows.push_back({p.ore_diameter_mm, p.simulated_diameter_mm,
                           static_cast<int64_t>(extraction.size()), Summarise(lot).mean,
                           Summarise(sample).mean, e.mean, n_e > 1 ? e.sd : std::nan(""),
                           n_e > 1 ? e.sd / std::sqrt(n_e) : std::nan(""), a.mean, a.sd,
                           Summarise(count).mean, Summarise(delimitation).mean, p.lot_count,
                           p.delimited_count, p.sample_count, p.extraction_pct,
                           p.extraction_jackknife_se_pct, p.retention_pct, p.ballistic_count, p.fse_free_extraction_pct,
                           p.fse_free_extraction_se_pct, p.fse_free_extraction_jackknife_se_pct,
                           FewParticlesNote(p.lot_count)});
  }
  Table mouth;
  mouth.text_digits = 4;  // a few particles' counts support no more
  mouth.columns = {"ore_size_mm",     "ballistic_count_total", "delimited_count_total",
                   "turned_away_edges_pct", "turned_away_clear_pct", "gained_pct"};
  for (const dem::scenario::PooledGroupTally& p : *pooled) {
    auto pct = [&](int64_t n) {
      return p.ballistic_count > 0 ? 100.0 * static_cast<double>(n) / p.ballistic_count
                                   : std::numeric_limits<double>::quiet_NaN();
    };
    mouth.rows.push_back({p.ore_diameter_mm, p.ballistic_count, p.delimited_count,
                          pct(p.turned_away_at_edges_count), pct(p.turned_away_in_clear_count),
                          pct(p.gained_count)});
  }
  std::vector<double> lot_grade, sample_grade, bias;
  int obstructed = 0, overflowed = 0;
  bool balance = true;
  for (const auto& r : runs) {
    lot_grade.push_back(r.lot_grade_g_t);
    sample_grade.push_back(r.sample_grade_g_t);
    bias.push_back(r.grade_bias_pct);
    obstructed += r.obstructed;
    overflowed += r.overflowed;
    balance = balance && r.mass_balance_ok;
  }
  const MeanSd b = Summarise(bias);
  const double half_ci = StudentT95(static_cast<int>(runs.size())) * b.sd / std::sqrt(runs.size());
  Table summary;
  summary.columns = {"quantity", "value", "unit"};
  summary.rows = {
      {std::string("lot_grade_mean"), Summarise(lot_grade).mean, c.params.ore.grade_unit},
      {std::string("sample_grade_mean"), Summarise(sample_grade).mean, c.params.ore.grade_unit},
      {std::string("grade_bias_mean"), b.mean, std::string("%")},
      {std::string("grade_bias_sd"), b.sd, std::string("%")},
      {std::string("grade_bias_ci95_low"), b.mean - half_ci, std::string("%")},
      {std::string("grade_bias_ci95_high"), b.mean + half_ci, std::string("%")},
      {std::string("runs_obstructed"), static_cast<int64_t>(obstructed), std::string("-")},
      {std::string("runs_overflowed"), static_cast<int64_t>(overflowed), std::string("-")},
      {std::string("mass_balance_ok_all_runs"), balance, std::string("-")},
  };
  if (c.format == Format::kTable) std::cout << "\nruns\n";
  per_run.Print(std::cout, c.format);
  if (c.format == Format::kTable)
    std::cout << "\nextraction by size group over the replicates (paper Eq. 1)\n";
  groups.Print(std::cout, c.format);
  if (c.format == Format::kTable) {
    std::cout << "\nat the mouth over the replicates (of the ballistic count: heading between "
                 "the lips in free fall from 2 d_max above them)\n";
    mouth.Print(std::cout, c.format);
  }
  if (c.format == Format::kTable) std::cout << "\ngrade bias over the replicates (paper Table 8)\n";
  summary.Print(std::cout, c.format);
  return balance ? 0 : 1;
}

}  // namespace

int RunCutterCommand(CutterCommand& c) {
  absl::StatusOr<dem::scenario::Scale> scale = dem::scenario::ParseScale(c.scale);
  if (!scale.ok()) {
    std::cerr << scale.status().message() << "\n";
    return 2;
  }
  c.params.scale = *scale;
  if (c.until_se_of != "eq1") c.params.until_fse_free_se_pct = c.until_se_pct;
  if (c.until_se_of != "fse_free") c.params.until_eq1_se_pct = c.until_se_pct;
  if (absl::Status s = dem::scenario::ValidateCutter(c.params); !s.ok()) {
    std::cerr << "sim cutter: " << s.message() << "\n";
    return 2;
  }
  if (c.replicates > 1) {
    std::vector<dem::scenario::CutterResult> runs;
    dem::scenario::CutterParams p = c.params;
    for (int k = 0; k < c.replicates; ++k) {
      p.seed = c.params.seed + k;
      ProgressBar bar(fmt::format("cutter seed {} ({}/{})", p.seed, k + 1, c.replicates));
      absl::StatusOr<dem::scenario::CutterResult> r =
          dem::scenario::RunCutter(p, [&](double f) { bar.Update(f); });
      if (!r.ok()) {
        std::cerr << "sim cutter: seed " << p.seed << ": " << r.status().message() << "\n";
        return 1;
      }
      runs.push_back(std::move(*r));
    }
    if (c.format == Format::kTable) {
      std::cout << fmt::format(
          "cutter: A {} mm, edge {} deg, cutter angle {} deg, V {} cm/s, feed {} t/h, "
          "scale {}, seeds {}..{}, {} cut{} per run\n",
          c.params.aperture_mm, c.params.edge_angle_deg, c.params.cutter_angle_deg,
          c.params.velocity_cm_s, c.params.feed_t_h, c.scale, c.params.seed,
          c.params.seed + c.replicates - 1, c.params.cuts, c.params.cuts == 1 ? "" : "s");
      std::cout << OreLine(c.params.ore);
      for (const std::string& change : runs.front().preset_changes)
        std::cout << "preset: " << change << "\n";
      for (size_t k = 0; k < runs.size(); ++k) {
        for (const std::string& note : runs[k].run_notes)
          std::cout << "note: seed " << c.params.seed + k << ": " << note << "\n";
      }
    }
    return PrintReplicates(c, runs);
  }
  absl::StatusOr<dem::scenario::CutterResult> result;
  {
    ProgressBar bar("cutter");
    result = dem::scenario::RunCutter(c.params, [&](double f) { bar.Update(f); });
  }
  if (!result.ok()) {
    std::cerr << "sim cutter: " << result.status().message() << "\n";
    return 1;
  }
  const dem::scenario::CutterResult& r = *result;
  if (c.format == Format::kJson) {
    PrintCutterJson(c.params, r);
    return r.mass_balance_ok ? 0 : 1;
  }
  Table groups;
  groups.text_digits = 4;  // a few particles' counts support no more
  groups.columns = {"ore_size_mm", "simulated_size_mm", "lot_count", "lot_kg", "lot_pct",
                    "sample_count",
                    "sample_kg", "sample_pct", "extraction_pct", "extraction_se_pct",
                    "fse_free_pct", "fse_free_se_pct", "absolute_pct", "delimited_pct",
                    "retained_pct", "note"};
  for (const auto& t : r.groups) {
    groups.rows.push_back({t.ore_diameter_mm, t.simulated_diameter_mm, t.lot_count, t.lot_mass_kg, t.lot_percent, t.sample_count,
                           t.sample_mass_kg, t.sample_percent, t.extraction_pct,
                           t.extraction_se_pct, t.fse_free_extraction_pct,
                           t.fse_free_extraction_se_pct,
                           t.absolute_extraction_pct, t.delimitation_pct, t.retention_pct,
                           FewParticlesNote(t.lot_count)});
  }
  // Percentages of the ballistic count: of what was heading between the lips, how much the
  // edges and the crowd above the slot turned away, and how much came in from outside.
  Table mouth;
  mouth.text_digits = 4;  // a few particles' counts support no more
  mouth.columns = {"ore_size_mm",     "ballistic_count",   "delimited_count",
                   "turned_away_edges_pct", "turned_away_clear_pct", "gained_pct"};
  for (const auto& t : r.groups) {
    const double ballistic = static_cast<double>(t.ballistic_count);
    auto pct = [&](int64_t n) {
      return ballistic > 0 ? 100.0 * static_cast<double>(n) / ballistic
                           : std::numeric_limits<double>::quiet_NaN();
    };
    mouth.rows.push_back({t.ore_diameter_mm, t.ballistic_count, t.delimited_count,
                          pct(t.turned_away_at_edges_count), pct(t.turned_away_in_clear_count),
                          pct(t.gained_count)});
  }
  Table summary;
  summary.columns = {"quantity", "value", "unit"};
  summary.rows = {
      {std::string("lot_grade"), r.lot_grade_g_t, c.params.ore.grade_unit},
      {std::string("sample_grade"), r.sample_grade_g_t, c.params.ore.grade_unit},
      {std::string("grade_bias"), r.grade_bias_pct, std::string("%")},
      {std::string("lot_mass"), r.lot_mass_kg, std::string("kg")},
      {std::string("sample_mass"), r.sample_mass_kg, std::string("kg")},
      {std::string("ideal_increment_QW/V"), r.ideal_increment_kg, std::string("kg")},
      {std::string("cuts"), static_cast<int64_t>(r.cuts), std::string("-")},
      {std::string("lot_window"), r.lot_window_s, std::string("s")},
      {std::string("obstructed"), std::string(r.obstructed ? "yes" : "no"), std::string("-")},
      {std::string("overflowed"), std::string(r.overflowed ? "yes" : "no"), std::string("-")},
      {std::string("held_in_cutter"), r.held_in_cutter_kg, std::string("kg")},
      {std::string("draining_at_end"), r.draining_kg, std::string("kg")},
      {std::string("held_on_lips"), r.held_on_lips_kg, std::string("kg")},
      {std::string("peak_held_on_lips_during_cut"), r.peak_held_on_lips_kg, std::string("kg")},
      {std::string("mean_held_on_lips_during_cut"), r.mean_held_on_lips_kg, std::string("kg")},
      {std::string("mass_balance_ok"), r.mass_balance_ok, std::string("-")},
      {std::string("particles_inserted"), r.particles_inserted, std::string("-")},
      {std::string("peak_particles"), r.peak_particles, std::string("-")},
      {std::string("time_step"), r.time_step_s, std::string("s")},
      {std::string("steps"), r.steps, std::string("-")},
      {std::string("simulated_time"), r.simulated_time_s, std::string("s")},
      {std::string("wall_time"), r.wall_seconds, std::string("s")},
  };
  if (c.format == Format::kTable) {
    std::cout << fmt::format(
        "cutter: A {} mm, edge {} deg, cutter angle {} deg, V {} cm/s, feed {} t/h, "
        "scale {}, seed {}, {} cut{}\n",
        c.params.aperture_mm, c.params.edge_angle_deg, c.params.cutter_angle_deg,
        c.params.velocity_cm_s, c.params.feed_t_h, c.scale, c.params.seed, c.params.cuts,
        c.params.cuts == 1 ? "" : "s");
    std::cout << OreLine(c.params.ore);
    for (const std::string& change : r.preset_changes) std::cout << "preset: " << change << "\n";
    for (const std::string& note : r.run_notes) std::cout << "note: " << note << "\n";
    std::cout << "\nextraction by size group (paper Eq. 1; absolute = sample / (Q_i W / V))\n";
  }
  groups.Print(std::cout, c.format);
  if (c.format == Format::kTable) {
    std::cout << "\nat the mouth (of the ballistic count: heading between the lips in free fall "
                 "from 2 d_max above them)\n";
    mouth.Print(std::cout, c.format);
  }
  if (c.format == Format::kTable) std::cout << "\ngrade bias (paper Table 8) and diagnostics\n";
  summary.Print(std::cout, c.format);
  if (c.format == Format::kTable) PrintStrokes(r);
  if (!r.mass_balance_ok) std::cerr << "mass balance: " << r.mass_balance_note << "\n";
  for (const std::string& f : r.files_written) {
    if (c.format == Format::kTable) std::cout << "wrote " << f << "\n";
  }
  return r.mass_balance_ok ? 0 : 1;
}

}  // namespace crosscut
