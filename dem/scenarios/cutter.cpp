#include "dem/scenarios/cutter.h"

#include <algorithm>
#include <cmath>

#include "absl/strings/str_format.h"
#include "dem/scenarios/cutter_run.h"
#include "spdlog/spdlog.h"

namespace dem::scenario {
namespace {

constexpr double kDeg = M_PI / 180.0;
constexpr int kMaxCuts = 50;

// Simulated width of the stream for each preset, in largest diameters: narrow enough to
// be cheap, wide enough that the skirts do not decide the flow.
double PresetWidth(Scale scale, double stream_width, double largest_diameter) {
  switch (scale) {
    case Scale::kSmoke:
    case Scale::kTiny:  // refused by ValidateCutter
      return std::min(stream_width, 2.0 * largest_diameter);
    case Scale::kStandard:
      return std::min(stream_width, 4.0 * largest_diameter);
    case Scale::kPaper:
      return stream_width;
  }
  return stream_width;
}

// Factor on every particle diameter and on the aperture, so that aperture / d_max, the size
// ratios and the Bond number f of the adhesion are all kept. At a kept mass flux a factor s
// divides the particle count by s^3 (s^2 in a stream s times wider) and multiplies the time
// step by s; the coarsest group's count per increment falls only as 1 / s, so composite
// strokes buy its statistics back far cheaper than the real sizes would (docs/cutter.md).
double PresetParticleScale(Scale scale) {
  switch (scale) {
    case Scale::kSmoke:
    case Scale::kTiny:  // refused by ValidateCutter
      return 4.0;
    case Scale::kStandard:
      return 2.0;
    case Scale::kPaper:
      return 1.0;
  }
  return 1.0;
}

absl::Status ValidateStoppingRule(const CutterParams& p) {
  for (const auto& [name, value] : {std::pair{"until_fse_free_se_pct", p.until_fse_free_se_pct},
                                    std::pair{"until_eq1_se_pct", p.until_eq1_se_pct}}) {
    if (!(value >= 0.0 && value <= 100.0)) {
      return absl::InvalidArgumentError(absl::StrFormat(
          "%s=%g %% must be in [0, 100] (0 = no stopping rule)", name, value));
    }
  }
  if (!StoppingRuleOn(p)) return absl::OkStatus();
  if (p.max_cuts < MinimumStrokes(p) || p.max_cuts > kMaxCuts) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "max_cuts=%d must be in [%d, %d]: the stopping rule takes at least max(cuts=%d, 3) "
        "strokes (its jackknife needs 3)",
        p.max_cuts, MinimumStrokes(p), kMaxCuts, p.cuts));
  }
  return absl::OkStatus();
}

}  // namespace

bool StoppingRuleOn(const CutterParams& p) {
  return p.until_fse_free_se_pct > 0.0 || p.until_eq1_se_pct > 0.0;
}
int MinimumStrokes(const CutterParams& p) { return StoppingRuleOn(p) ? std::max(p.cuts, 3) : p.cuts; }
int PlannedStrokes(const CutterParams& p) { return StoppingRuleOn(p) ? p.max_cuts : p.cuts; }

absl::Status ValidateCutter(const CutterParams& p) {
  if (p.scale == Scale::kTiny) {
    return absl::InvalidArgumentError(
        "cutter: scale=tiny must be smoke, standard or paper: tiny is the lab tests' "
        "characterisation preset, and the cutter's cheapest is smoke");
  }
  struct Check {
    const char* name;
    double value, lo, hi;
    const char* unit;
  };
  const Check checks[] = {
      {"aperture_mm", p.aperture_mm, 1.0, 1000.0, "mm"},
      {"edge_angle_deg", p.edge_angle_deg, 1.0, 90.0, "deg"},
      {"cutter_angle_deg", p.cutter_angle_deg, 10.0, 80.0, "deg"},
      {"velocity_cm_s", p.velocity_cm_s, 5.0, 300.0, "cm/s"},
      {"feed_t_h", p.feed_t_h, 1.0, 5000.0, "t/h"},
      {"belt_speed_m_s", p.belt_speed_m_s, 0.2, 8.0, "m/s"},
      {"stream_width_m", p.stream_width_m, 0.01, 3.0, "m"},
      {"drop_height_m", p.drop_height_m, 0.2, 3.0, "m"},
      {"flap_distance_m", p.flap_distance_m, 0.02, 1.0, "m"},
      {"flap_angle_deg", p.flap_angle_deg, 30.0, 90.0, "deg"},
      {"flap_length_m", p.flap_length_m, 0.05, 2.0, "m"},
      {"cutter_depth_m", p.cutter_depth_m, 0.02, 2.0, "m"},
      {"lip_face_length_m", p.lip_face_length_m, 0.005, 0.5, "m"},
      {"cutter_margin_m", p.cutter_margin_m, 0.0, 1.0, "m"},
      {"outlet_height_m", p.outlet_height_m, 0.0, 1.0, "m"},
      {"acceleration_m_s2", p.acceleration_m_s2, 0.1, 100.0, "m/s^2"},
      {"drain_time_s", p.drain_time_s, 0.0, 30.0, "s"},
      {"simulated_width_m", p.simulated_width_m, 0.0, 3.0, "m"},
      {"particle_scale", p.particle_scale, 0.0, 10.0, "-"},
      {"vtk_interval_s", p.vtk_interval_s, 1e-4, 10.0, "s"},
  };
  for (const Check& c : checks) {
    if (absl::Status s = CheckRange(c.name, c.value, c.lo, c.hi, c.unit); !s.ok()) return s;
  }
  if (p.threads < 0 || p.threads > 1024) {
    return absl::InvalidArgumentError(
        absl::StrFormat("threads=%d must be in [0, 1024] (0 = all cores)", p.threads));
  }
  if (p.cuts < 1 || p.cuts > kMaxCuts) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "cuts=%d must be in [1, %d] (increments in the composite sample)", p.cuts, kMaxCuts));
  }
  if (absl::Status s = ValidateStoppingRule(p); !s.ok()) return s;
  if (p.simulated_width_m > p.stream_width_m) {
    return absl::InvalidArgumentError(
        absl::StrFormat("simulated_width_m=%g must not exceed stream_width_m=%g",
                        p.simulated_width_m, p.stream_width_m));
  }
  const double flap_bottom = p.drop_height_m - p.flap_length_m * std::sin(p.flap_angle_deg * kDeg);
  if (flap_bottom < 0.05) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "flap_length_m=%g at flap_angle_deg=%g reaches %g m above the lip plane; the flap must "
        "end at least 0.05 m above it (raise drop_height_m=%g or shorten the flap)",
        p.flap_length_m, p.flap_angle_deg, flap_bottom, p.drop_height_m));
  }
  return BindOreModel(p.ore).status();
}

CutterPreset ResolveCutterPreset(const CutterParams& params) {
  CutterPreset preset;
  preset.particle_scale =
      params.particle_scale > 0.0 ? params.particle_scale : PresetParticleScale(params.scale);
  preset.aperture_mm = params.aperture_mm * preset.particle_scale;
  for (const SizeGroup& g : params.ore.groups) {
    preset.largest_diameter_mm =
        std::max(preset.largest_diameter_mm, g.diameter_mm * preset.particle_scale);
  }
  preset.simulated_width_m =
      params.simulated_width_m > 0.0
          ? params.simulated_width_m
          : PresetWidth(params.scale, params.stream_width_m, preset.largest_diameter_mm * 1e-3);
  preset.simulated_feed_kg_s =
      params.feed_t_h / 3.6 / params.stream_width_m * preset.simulated_width_m;
  return preset;
}

absl::StatusOr<CutterResult> RunCutter(const CutterParams& params,
                                       const std::function<void(double)>& progress) {
  if (absl::Status s = ValidateCutter(params); !s.ok()) return s;
  double shortfall = 0.0;
  absl::StatusOr<CutterResult> first = RunCutterParked(params, progress, 0.0, &shortfall);
  if (first.ok() || shortfall <= 0.0 || absl::IsCancelled(first.status())) return first;
  // A thin stream (a low feed rate) leaves the flap further upstream than its edge, and
  // the pilot only finds out once the cutter is built. Park it clear of what the pilot saw
  // and run again: same seed, so the same stream.
  const double offset = shortfall + 0.02;
  spdlog::info("cutter: {}; parking the cutter {:.3f} m further upstream and starting again",
               std::string(first.status().message()), offset);
  double again = 0.0;
  absl::StatusOr<CutterResult> second = RunCutterParked(params, progress, offset, &again);
  if (second.ok()) {
    second->run_notes.push_back(absl::StrFormat(
        "the cutter was parked %.3f m further upstream than the flap's edge suggests: the "
        "pilot found the stream at x=%.3f m",
        offset, second->stream_x_min_m));
  }
  return second;
}

}  // namespace dem::scenario
