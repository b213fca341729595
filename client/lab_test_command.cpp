// `crosscut sim lifting_cylinder|shear_box|draw_down`.
#include <iostream>

#include "client/format_option.h"
#include "client/progress_bar.h"
#include "client/scenario_commands.h"
#include "client/summary_stats.h"
#include "fmt/format.h"

namespace crosscut {

void AddLabTestOptions(CLI::App* app, LabTestCommand& c) {
  dem::scenario::LabTestParams& p = c.params;
  app->add_option("--scale", c.scale,
                  "tiny (a few hundred particles, seconds a run: for blind trials), smoke (a "
                  "minute or two on one core), standard (the paper's Solution 2 lifting cylinder: "
                  "11 min on one core) or paper (the paper's sizes and apparatus; hours)")
      ->check(CLI::IsMember(dem::scenario::ScaleNames()))
      ->capture_default_str();
  AddSeedOption(app, &p.seed, "random seed of the fill");
  app->add_option("--replicates", c.replicates,
                  "runs with seeds seed, seed+1, ...; prints each angle's mean and sd over them")
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  app->add_option("--threads", p.threads, "TBB threads (0 = all cores)")->capture_default_str();
  app->add_option("--finest-diameter", p.finest_diameter_mm,
                  "coarsen every finer size group to this diameter, mm (0 = the preset's: smoke "
                  "10, standard 6.3, paper none)")
      ->capture_default_str();
  app->add_option("--simulated-width", p.simulated_width_m,
                  "width between the box's side walls, m (0 = the preset's: smoke 6, standard 8 "
                  "largest diameters, paper the box's)")
      ->capture_default_str();
  app->add_option("--fill-fraction", p.fill_fraction,
                  "fill this fraction of the apparatus height, - (0 = the preset's: smoke "
                  "cylinder 0.5, else 1)")
      ->capture_default_str();
  app->add_option("--static-speed", p.static_speed_m_s,
                  "static when 99 % of the particles are below this, m/s")
      ->capture_default_str();
  app->add_option("--static-hold", p.static_hold_s,
                  "... for this long, s (0 = the preset's: smoke 0.1, else 0.5)")
      ->capture_default_str();
  app->add_option("--max-settle", p.max_settle_s,
                  "give up settling after this long, flagged, s (0 = the preset's: cylinder smoke "
                  "0.6, else 2; boxes smoke 2.5, else 3)")
      ->capture_default_str();
  switch (p.test) {
    case dem::scenario::LabTest::kLiftingCylinder:
      app->add_option("--diameter", p.cylinder_diameter_m, "cylinder inner diameter, m")
          ->capture_default_str();
      app->add_option("--height", p.cylinder_height_m, "cylinder height, m")->capture_default_str();
      app->add_option("--lift-speed", p.lift_speed_m_s, "lifting speed, m/s")
          ->capture_default_str();
      break;
    case dem::scenario::LabTest::kShearBox:
      app->add_option("--length", p.shear_box_length_m, "box length along the slope, m")
          ->capture_default_str();
      app->add_option("--width", p.shear_box_width_m, "box width, m")->capture_default_str();
      app->add_option("--height", p.shear_box_height_m, "box height, m")->capture_default_str();
      app->add_option("--flap-speed", p.flap_speed_m_s, "the flap is lifted at this speed, m/s")
          ->capture_default_str();
      break;
    case dem::scenario::LabTest::kDrawDown:
      app->add_option("--opening-fraction", p.opening_fraction,
                      "bottom opening of the upper box / its length, -")
          ->capture_default_str();
      app->add_option("--trapdoor-speed", p.trapdoor_speed_m_s,
                      "the trapdoor drops away at this speed, m/s")
          ->capture_default_str();
      break;
  }
  AddScenarioOutputOptions(app, p.vtk_directory, p.vtk_interval_s, p.vtk_format, p.ore, &c.format);
}

namespace {

std::string Header(const LabTestCommand& c, const dem::scenario::LabTestResult& r) {
  std::string out = fmt::format("{}: scale {}, seed {}\n", dem::scenario::LabTestName(r.test),
                                c.scale, c.params.seed);
  out += "model: " + r.model_spec + "\n";
  for (const std::string& change : r.preset_changes) out += "preset: " + change + "\n";
  return out;
}

void PrintJson(const LabTestCommand& c, const dem::scenario::LabTestResult& r) {
  std::string out = "{\n";
  out += fmt::format("  \"scenario\": \"{}\",\n  \"scale\": \"{}\",\n  \"seed\": {},\n",
                     dem::scenario::LabTestName(r.test), c.scale, c.params.seed);
  out += "  \"angles\": [\n";
  for (size_t k = 0; k < r.angles.size(); ++k) {
    const auto& a = r.angles[k];
    std::string fits;
    for (size_t f = 0; f < a.result.fits.size(); ++f) {
      const auto& fit = a.result.fits[f];
      fits += fmt::format("{{\"angle_deg\": {}, \"r_squared\": {}, \"points\": {}}}{}",
                          JsonNumber(fit.angle_deg), JsonNumber(fit.r_squared), fit.points,
                          f + 1 < a.result.fits.size() ? ", " : "");
    }
    out += fmt::format(
        "    {{\"name\": \"{}\", \"where\": \"{}\", \"angle_deg\": {}, \"spread_deg\": {}, "
        "\"min_r_squared\": {}, \"pieces_used\": {}, \"valid\": {}, \"note\": \"{}\", "
        "\"fits\": [{}]}}{}\n",
        a.name, a.where, JsonNumber(a.result.angle_deg), JsonNumber(a.result.spread_deg),
        JsonNumber(a.result.min_r_squared), a.result.sectors_used, a.result.valid, a.result.note,
        fits, k + 1 < r.angles.size() ? "," : "");
  }
  out += "  ],\n";
  out += fmt::format(
      "  \"flowed\": {},\n  \"fill_mass_kg\": {},\n  \"fill_count\": {},\n  \"moved_mass_kg\": "
      "{},\n  \"bulk_density_kg_m3\": {},\n  \"static_reached\": {},\n  \"settle_time_s\": {},\n"
      "  \"max_speed_m_s\": {},\n  \"p99_speed_m_s\": {},\n  \"particles\": {},\n  \"steps\": {},\n  \"time_step_s\": {},\n"
      "  \"simulated_time_s\": {},\n  \"wall_seconds\": {},\n  \"model\": \"{}\"\n}}\n",
      r.flowed, r.fill_mass_kg, r.fill_count, r.moved_mass_kg, r.bulk_density_kg_m3,
      r.static_reached, r.settle_time_s, r.max_speed_m_s, r.p99_speed_m_s, r.particles, r.steps, r.time_step_s,
      r.simulated_time_s, r.wall_seconds, r.model_spec);
  std::cout << out;
}

int PrintOne(const LabTestCommand& c, const dem::scenario::LabTestResult& r) {
  if (c.format == Format::kJson) {
    PrintJson(c, r);
    return 0;
  }
  Table angles;
  angles.columns = {"angle", "where", "mean_deg", "spread_deg", "pieces_used",
                    "pieces", "min_r_squared", "valid"};
  for (const auto& a : r.angles) {
    angles.rows.push_back({a.name, a.where, a.result.angle_deg, a.result.spread_deg,
                           static_cast<int64_t>(a.result.sectors_used),
                           static_cast<int64_t>(a.result.fits.size()), a.result.min_r_squared,
                           a.result.valid});
  }
  Table fits;
  fits.columns = {"angle", "piece", "angle_deg", "r_squared", "points"};
  for (const auto& a : r.angles) {
    for (size_t k = 0; k < a.result.fits.size(); ++k) {
      const auto& f = a.result.fits[k];
      fits.rows.push_back({a.name, static_cast<int64_t>(k), f.angle_deg, f.r_squared,
                           static_cast<int64_t>(f.points)});
    }
  }
  Table summary;
  summary.columns = {"quantity", "value", "unit"};
  summary.rows = {
      {std::string("flowed"), std::string(r.flowed ? "yes" : "no"), std::string("-")},
      {std::string("fill_mass"), r.fill_mass_kg, std::string("kg")},
      {std::string("fill_particles"), r.fill_count, std::string("-")},
      {std::string("moved_mass"), r.moved_mass_kg, std::string("kg")},
      {std::string("bulk_density"), r.bulk_density_kg_m3, std::string("kg/m^3")},
      {std::string("static_reached"), std::string(r.static_reached ? "yes" : "no"),
       std::string("-")},
      {std::string("settle_time"), r.settle_time_s, std::string("s")},
      {std::string("max_speed_at_end"), r.max_speed_m_s, std::string("m/s")},
      {std::string("p99_speed_at_end"), r.p99_speed_m_s, std::string("m/s")},
      {std::string("time_step"), r.time_step_s, std::string("s")},
      {std::string("steps"), r.steps, std::string("-")},
      {std::string("simulated_time"), r.simulated_time_s, std::string("s")},
      {std::string("wall_time"), r.wall_seconds, std::string("s")},
  };
  if (c.format == Format::kTable) std::cout << Header(c, r) << "\nangles\n";
  angles.Print(std::cout, c.format);
  if (c.format == Format::kTable) std::cout << "\nfits per sector or slice\n";
  fits.Print(std::cout, c.format);
  if (c.format == Format::kTable) std::cout << "\ndiagnostics\n";
  summary.Print(std::cout, c.format);
  for (const std::string& f : r.files_written) {
    if (c.format == Format::kTable) std::cout << "wrote " << f << "\n";
  }
  for (const auto& a : r.angles) {
    if (!a.result.valid) std::cerr << a.name << ": no valid measurement: " << a.result.note << "\n";
  }
  return 0;
}

int PrintReplicates(const LabTestCommand& c,
                    const std::vector<dem::scenario::LabTestResult>& runs) {
  Table per_run;
  per_run.columns = {"seed"};
  for (const auto& a : runs.front().angles) per_run.columns.push_back(a.name + "_deg");
  for (const char* col : {"flowed", "static_reached", "fill_kg", "wall_s"})
    per_run.columns.push_back(col);
  for (size_t k = 0; k < runs.size(); ++k) {
    const auto& r = runs[k];
    std::vector<Cell> row = {static_cast<int64_t>(c.params.seed + k)};
    for (const auto& a : r.angles) row.push_back(a.result.angle_deg);
    row.push_back(std::string(r.flowed ? "yes" : "no"));
    row.push_back(std::string(r.static_reached ? "yes" : "no"));
    row.push_back(r.fill_mass_kg);
    row.push_back(r.wall_seconds);
    per_run.rows.push_back(row);
  }
  Table summary;
  summary.columns = {"angle", "where", "n", "mean_deg", "sd_deg", "ci95_low_deg",
                     "ci95_high_deg"};
  for (size_t a = 0; a < runs.front().angles.size(); ++a) {
    std::vector<double> values;
    values.reserve(runs.size());
    for (const auto& r : runs) values.push_back(r.angles[a].result.angle_deg);
    int n = 0;
    for (double v : values) n += std::isfinite(v);
    const MeanSd m = Summarise(values);
    const double half = n > 1 ? StudentT95(n) * m.sd / std::sqrt(n) : std::nan("");
    summary.rows.push_back({runs.front().angles[a].name, runs.front().angles[a].where,
                            static_cast<int64_t>(n), m.mean, m.sd, m.mean - half, m.mean + half});
  }
  if (c.format == Format::kTable) std::cout << Header(c, runs.front()) << "\nruns\n";
  per_run.Print(std::cout, c.format);
  if (c.format == Format::kTable) std::cout << "\nangles over the replicates\n";
  summary.Print(std::cout, c.format);
  return 0;
}

}  // namespace

int RunLabTestCommand(LabTestCommand& c) {
  const char* name = dem::scenario::LabTestName(c.params.test);
  absl::StatusOr<dem::scenario::Scale> scale = dem::scenario::ParseScale(c.scale);
  if (!scale.ok()) {
    std::cerr << scale.status().message() << "\n";
    return 2;
  }
  c.params.scale = *scale;
  if (absl::Status s = dem::scenario::ValidateLabTest(c.params); !s.ok()) {
    std::cerr << "sim " << name << ": " << s.message() << "\n";
    return 2;
  }
  std::vector<dem::scenario::LabTestResult> runs;
  dem::scenario::LabTestParams p = c.params;
  for (int k = 0; k < c.replicates; ++k) {
    p.seed = c.params.seed + k;
    if (c.replicates > 1 && !c.params.vtk_directory.empty()) {
      p.vtk_directory = fmt::format("{}/seed_{}", c.params.vtk_directory, p.seed);
    }
    ProgressBar bar(c.replicates > 1 ? fmt::format("{} seed {} ({}/{})", name, p.seed, k + 1,
                                                   c.replicates)
                                     : std::string(name));
    absl::StatusOr<dem::scenario::LabTestResult> r =
        dem::scenario::RunLabTest(p, [&](double f) { bar.Update(f); });
    if (!r.ok()) {
      std::cerr << "sim " << name << ": seed " << p.seed << ": " << r.status().message() << "\n";
      return 1;
    }
    runs.push_back(std::move(*r));
  }
  return runs.size() == 1 ? PrintOne(c, runs.front()) : PrintReplicates(c, runs);
}

}  // namespace crosscut
