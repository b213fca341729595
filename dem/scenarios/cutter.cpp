#include "dem/scenarios/cutter.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <limits>

#include "absl/strings/str_format.h"
#include "dem/io/particle_output.h"
#include "dem/simulation.h"
#include "fmt/format.h"
#include "spdlog/spdlog.h"

namespace dem::scenario {
namespace {

constexpr double kDeg = M_PI / 180.0;
// Rest between a stroke's stop and the reverse stroke's start, as a sampler's drive pauses.
constexpr double kReversalDwell = 0.05;  // s
constexpr int kMaxCuts = 50;

// Where a particle ended up; every inserted particle has exactly one of these at the end.
enum class Fate : uint8_t { kActive, kSample, kReject, kLeft };

// Where a particle was heading, judged in free fall from 2 d_max above the lips: outside
// the aperture, inside it clear of the edges, or inside within one radius of an edge (a
// sphere there strikes the edge on its way in).
enum class MouthPrediction : uint8_t { kNone, kOutside, kInsideClear, kInsideEdgeBand };

// Simulated width of the stream for each preset, in largest diameters: narrow enough to
// be cheap, wide enough that the skirts do not decide the flow.
double PresetWidth(Scale scale, double stream_width, double largest_diameter) {
  switch (scale) {
    case Scale::kSmoke:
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
      return 4.0;
    case Scale::kStandard:
      return 2.0;
    case Scale::kPaper:
      return 1.0;
  }
  return 1.0;
}

// The cutter body in its own frame: aperture centred on x = 0, lip plane z = 0, slot
// along y; the bottom falls towards -y at the cutter angle into the receptacle.
struct CutterShape {
  double half_aperture, half_length, depth, low_z, outlet_height, lip_dx, lip_dz;
  double receptacle_length, receptacle_depth;
};

Wall BuildCutter(const CutterShape& c, double x_park) {
  Wall cutter;
  cutter.name = "cutter";
  cutter.material = kSteel;
  const double a = c.half_aperture, l = c.half_length;
  const Vec3 o(x_park, 0, 0);
  // Named pieces, for the walls' `part` array in the ParaView output. The leading lip is
  // at +x, the side that meets the stream first on the first stroke.
  auto add = [&](const char* piece, const Vec3& origin, const Vec3& u, const Vec3& v) {
    AppendMesh(cutter, MakeRectangle(piece, o + origin, u, v, kSteel));
  };
  const double drop = c.low_z + c.depth;  // < 0: fall of the bottom over the slot length
  add("leading_lip", {a, -l, 0}, {c.lip_dx, 0, -c.lip_dz}, {0, 2 * l, 0});  // outer faces
  add("trailing_lip", {-a, -l, 0}, {-c.lip_dx, 0, -c.lip_dz}, {0, 2 * l, 0});
  add("leading_inner_wall", {a, -l, c.low_z}, {0, 2 * l, 0}, {0, 0, -c.low_z});
  add("trailing_inner_wall", {-a, -l, c.low_z}, {0, 2 * l, 0}, {0, 0, -c.low_z});
  add("high_end_wall", {-a, l, -c.depth}, {2 * a, 0, 0}, {0, 0, c.depth});
  add("low_end_wall", {-a, -l, c.low_z + c.outlet_height}, {2 * a, 0, 0},
      {0, 0, -c.low_z - c.outlet_height});
  add("bottom", {-a, l, -c.depth}, {2 * a, 0, 0}, {0, -2 * l, drop});  // inclined
  // Receptacle under the outlet: floor, sides and far end.
  const double rx = a + 0.02, ry = c.receptacle_length, rz = c.receptacle_depth;
  const double top = c.low_z + c.outlet_height, floor = c.low_z - rz;
  add("receptacle_floor", {-rx, -l - ry, floor}, {2 * rx, 0, 0}, {0, ry, 0});
  add("receptacle_trailing_side", {-rx, -l - ry, floor}, {0, ry, 0}, {0, 0, top - floor});
  add("receptacle_leading_side", {rx, -l - ry, floor}, {0, ry, 0}, {0, 0, top - floor});
  add("receptacle_far_end", {-rx, -l - ry, floor}, {2 * rx, 0, 0}, {0, 0, top - floor});
  // Its near end: under the bottom's low edge, and beside the outlet up to its top.
  add("receptacle_near_end", {-rx, -l, floor}, {2 * rx, 0, 0}, {0, 0, c.low_z - floor});
  add("receptacle_near_end", {-rx, -l, c.low_z}, {rx - a, 0, 0}, {0, 0, top - c.low_z});
  add("receptacle_near_end", {a, -l, c.low_z}, {rx - a, 0, 0}, {0, 0, top - c.low_z});
  return cutter;
}

// Translation that reaches `speed` after accelerating over speed^2 / (2 a), cruises, and
// stops after `distance`.
Motion CutterMotion(double start, double speed, double accel, double distance) {
  Motion m;
  m.kind = Motion::Kind::kTranslation;
  m.direction = Vec3::UnitX();
  m.start_time = start;
  m.speed = speed;
  m.acceleration = accel;
  m.deceleration = accel;
  m.distance = distance;
  return m;
}

double Quantile(std::vector<std::pair<double, double>> value_weight, double q) {
  std::sort(value_weight.begin(), value_weight.end());
  double total = 0.0;
  for (const auto& [v, w] : value_weight) total += w;
  double acc = 0.0;
  for (const auto& [v, w] : value_weight) {
    acc += w;
    if (acc >= q * total) return v;
  }
  return value_weight.empty() ? 0.0 : value_weight.back().first;
}

}  // namespace

absl::Status ValidateCutter(const CutterParams& p) {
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

namespace {

// One run with the cutter parked `park_offset_m` further upstream than the flap's edge
// suggests. If the pilot finds the stream too far upstream for the cutter to reach full
// speed before it, the run stops there and says by how much (`*park_shortfall_m`).
absl::StatusOr<CutterResult> RunCutterParked(const CutterParams& params,
                                             const std::function<void(double)>& progress,
                                             double park_offset_m, double* park_shortfall_m) {
  const CutterPreset preset = ResolveCutterPreset(params);
  CutterParams p = params;
  const double particle_scale = preset.particle_scale;
  for (SizeGroup& g : p.ore.groups) g.diameter_mm *= particle_scale;
  p.aperture_mm *= particle_scale;
  if (p.drain_time_s == 0.0) p.drain_time_s = p.scale == Scale::kSmoke ? 0.3 : 1.0;
  const auto wall_start = std::chrono::steady_clock::now();
  absl::StatusOr<BoundModel> bound = BindOreModel(p.ore);
  if (!bound.ok()) return bound.status();

  const std::vector<SizeGroup>& groups = p.ore.groups;
  double d_max = 0.0, d_min = 1e9;
  for (const SizeGroup& g : groups) {
    d_max = std::max(d_max, g.diameter_mm * 1e-3);
    d_min = std::min(d_min, g.diameter_mm * 1e-3);
  }
  CutterResult result;
  result.model_spec = bound->model.ToString();

  const double width = preset.simulated_width_m;
  const double flux = p.feed_t_h / 3.6 / p.stream_width_m;  // kg/s per m of stream width
  const double feed = preset.simulated_feed_kg_s;
  result.simulated_width_m = width;
  result.simulated_feed_kg_s = feed;
  if (particle_scale != 1.0) {
    result.preset_changes.push_back(fmt::format(
        "particle diameters and aperture x {:g}: {:g} to {:g} mm particles, aperture {:g} mm",
        particle_scale, d_min * 1e3, d_max * 1e3, p.aperture_mm));
  }
  if (width < p.stream_width_m) {
    result.preset_changes.push_back(fmt::format(
        "stream width {:.3f} m -> {:.3f} m simulated ({:.1f} largest diameters), feed {:.1f} -> "
        "{:.2f} t/h: mass flux per unit width kept at {:.2f} kg/s per m",
        p.stream_width_m, width, width / d_max, p.feed_t_h, feed * 3.6, flux));
  }
  result.preset_changes.push_back(fmt::format(
      "kept: aperture / largest diameter {:.2f}, cutter speed {:.2f} m/s, size distribution by "
      "mass, belt speed {:.2f} m/s, drop height {:.2f} m",
      p.aperture_mm * 1e-3 / d_max, p.velocity_cm_s / 100.0, p.belt_speed_m_s, p.drop_height_m));

  // Geometry (docs/cutter.md): belt head at x = 0, lip plane z = 0, stream across y.
  const double half_w = width / 2.0;
  const double belt_z = p.drop_height_m;
  const double batch_dt = std::max(0.01, 2.5 * d_max / p.belt_speed_m_s);
  const double batch_length = p.belt_speed_m_s * batch_dt;
  // The belt's last stretch: the feed lands on it and is carried off its head.
  const double belt_length = batch_length + 0.06;
  const double batch_solid = feed * batch_dt / p.ore.density;
  const double batch_height = std::max(2.0 * d_max, batch_solid / (0.3 * batch_length * width));
  const double flap_angle = p.flap_angle_deg * kDeg;
  const Vec3 flap_top(p.flap_distance_m, 0, belt_z + batch_height + 0.03);
  const Vec3 flap_u = p.flap_length_m * Vec3(std::cos(flap_angle), 0, -std::sin(flap_angle));
  const Vec3 flap_bottom = flap_top + flap_u;
  if (flap_bottom.z() < 0.05) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "the flap ends %g m above the lip plane with this feed's bed height %g m; raise "
        "drop_height_m=%g",
        flap_bottom.z(), batch_height, p.drop_height_m));
  }

  CutterShape shape;
  shape.half_aperture = p.aperture_mm * 1e-3 / 2.0;
  shape.half_length = half_w + p.cutter_margin_m;
  shape.depth = p.cutter_depth_m;
  shape.low_z = -p.cutter_depth_m - 2.0 * shape.half_length * std::tan(p.cutter_angle_deg * kDeg);
  // By default 4 d_max (an arch-free opening), but never more than 80 % of the end's depth.
  shape.outlet_height = p.outlet_height_m > 0.0
                            ? p.outlet_height_m
                            : std::min(std::max(4.0 * d_max, 0.04), -0.8 * shape.low_z);
  if (shape.outlet_height >= -shape.low_z) {
    return absl::InvalidArgumentError(
        absl::StrFormat("outlet_height_m=%g must be below the cutter's depth at its low end, %g m",
                        shape.outlet_height, -shape.low_z));
  }
  shape.lip_dx = p.lip_face_length_m * std::cos(p.edge_angle_deg * kDeg);
  shape.lip_dz = p.lip_face_length_m * std::sin(p.edge_angle_deg * kDeg);
  shape.receptacle_length = std::max(0.1, 6.0 * d_max);
  shape.receptacle_depth = 0.1;
  const double reach = shape.half_aperture + shape.lip_dx;  // centre to a lip's outer edge
  const double speed = p.velocity_cm_s / 100.0;
  const double accel_distance = speed * speed / (2.0 * p.acceleration_m_s2);
  const double clearance = 0.02;
  // Parked upstream of the stream. The stream leaves the flap's face about one particle
  // radius upstream of its lower edge, and the largest particles bounce back off the flap
  // by about as much again: keep 1.5 largest diameters and 20 mm clear of the edge.
  const double x_park =
      flap_bottom.x() - 0.02 - 1.5 * d_max - reach - accel_distance - clearance - park_offset_m;

  SimulationConfig config;
  config.materials = bound->materials;
  config.model = bound->model;
  config.overrides = bound->overrides;
  config.threads = p.threads;
  config.max_particles = p.max_particles;
  config.track_contact_forces = !p.vtk_directory.empty();  // for the frames only
  Wall belt = MakeRectangle("belt", {-belt_length, -half_w, belt_z}, {belt_length, 0, 0},
                            {0, width, 0}, kBelt);
  belt.surface_velocity = Vec3(p.belt_speed_m_s, 0, 0);
  config.walls.push_back(belt);
  const double skirt_bottom = flap_bottom.z() - 0.02;
  const double skirt_top = flap_top.z() + 0.05;
  const double skirt_end = flap_bottom.x() + 0.05;
  for (double side : {-half_w, half_w}) {
    config.walls.push_back(
        MakeRectangle(side < 0 ? "skirt_left" : "skirt_right", {-belt_length, side, skirt_bottom},
                      {skirt_end + belt_length, 0, 0}, {0, 0, skirt_top - skirt_bottom}, kSteel));
  }
  config.walls.push_back(
      MakeRectangle("flap", flap_top - Vec3(0, half_w, 0), flap_u, {0, width, 0}, kSteel));
  const size_t cutter_wall = config.walls.size();
  config.walls.push_back(BuildCutter(shape, x_park));
  const double floor_z = shape.low_z - shape.receptacle_depth - 0.05;
  config.domain = std::pair{Vec3(-belt_length - 0.2, -half_w - 0.5, floor_z),
                            Vec3(x_park + 5.0, half_w + 0.5, skirt_top + 0.5)};

  // Size of one particle per group.
  StratifiedFeed feeder(groups, p.ore.density);
  std::vector<double> radius(groups.size()), particle_mass(groups.size());
  for (size_t g = 0; g < groups.size(); ++g) {
    radius[g] = groups[g].diameter_mm * 1e-3 / 2.0;
    particle_mass[g] = feeder.ParticleMass(static_cast<int>(g));
  }
  // The simulation is created with the first batch: it needs particles to bind the model
  // (adhesive distance) and to choose the time step.
  std::mt19937_64 rng(p.seed);
  std::vector<int64_t> inserted(groups.size(), 0);
  auto make_batch = [&](const std::vector<std::pair<Vec3, double>>& obstacles) {
    std::vector<uint8_t> batch = feeder.Next(feed * batch_dt);
    std::vector<double> radii;
    for (uint8_t g : batch) radii.push_back(radius[g]);
    const Vec3 lo(-belt_length + 0.01, -half_w, belt_z + 0.001);
    const Vec3 hi = lo + Vec3(batch_length, width, batch_height);
    Placement placed = PlaceSpheres(radii, lo, hi, obstacles, rng);
    if (placed.placed.size() != batch.size()) {
      // Never silently feed less: a bed too dense to place is raised until it fits.
      Placement taller =
          PlaceSpheres(radii, lo, hi + Vec3(0, 0, 2 * batch_height), obstacles, rng, 1000);
      placed = std::move(taller);
    }
    std::vector<ParticleInit> inits;
    for (size_t k = 0; k < placed.placed.size(); ++k) {
      ParticleInit init;
      init.position = placed.positions[k];
      init.velocity = Vec3(p.belt_speed_m_s, 0, 0);
      init.size_group = batch[placed.placed[k]];
      init.radius = radius[init.size_group];
      init.material = kOre;
      inits.push_back(init);
    }
    return std::pair{inits, batch.size() - placed.placed.size()};
  };
  auto [first, unplaced0] = make_batch({});
  if (unplaced0 > 0) {
    return absl::InternalError(absl::StrFormat(
        "feed: %d particles of the first batch found no place in the %g m bed on the belt",
        unplaced0, batch_height));
  }
  for (const ParticleInit& init : first) {
    ++inserted[init.size_group];
  }
  absl::StatusOr<std::unique_ptr<Simulation>> created = Simulation::Create(config, first);
  if (!created.ok()) return created.status();
  Simulation& sim = **created;
  const double dt = sim.time_step().time_step;
  result.time_step_s = dt;

  // Per persistent id: fate, lowest-so-far flags and the height at the last check.
  std::vector<Fate> fate(first.size(), Fate::kActive);
  std::vector<uint8_t> crossed(first.size(), 0), entered(first.size(), 0);
  std::vector<uint8_t> in_lot(first.size(), 0);  // counted in the lot
  std::vector<float> last_z;
  for (const ParticleInit& init : first) last_z.push_back(static_cast<float>(init.position.z()));
  std::vector<int64_t> lot(groups.size(), 0), sample(groups.size(), 0), reject(groups.size(), 0),
      left(groups.size(), 0), held(groups.size(), 0), delimited(groups.size(), 0);
  // The mouth, as seen from a plane high enough above the lips that nothing has yet struck
  // them or been thrown back by them (a rebound at restitution 0.3 rises well under
  // 2 d_max): where each particle would cross the lip plane in free fall, against where
  // the cutter will be then.
  const double mouth_plane_z = 2.0 * d_max;
  std::vector<MouthPrediction> mouth(first.size(), MouthPrediction::kNone);
  std::vector<int64_t> ballistic(groups.size(), 0), turned_away_at_edges(groups.size(), 0),
      turned_away_in_clear(groups.size(), 0), gained(groups.size(), 0);

  // Timeline: feed; first arrivals at the lip plane; a pilot window that locates the
  // stream; the cutter's pass; the feed stops so that the stream stays steady to the end
  // of the cut; drain.
  const int check_every = std::max(1, static_cast<int>(std::lround(1e-4 / dt)));
  double next_batch = batch_dt;
  double first_arrival = -1.0, pilot_start = -1.0, pilot_end = -1.0;
  bool cutter_triggered = false;
  double cut_start = 1e300, cut_end = 1e300, feed_stop = 1e300, run_end = 1e300;
  // One lot window per stroke: the aperture over the stream.
  std::vector<std::pair<double, double>> windows;
  size_t windows_closed = 0;  // strokes whose fill has been checked
  auto in_window = [&](double t) {
    for (const auto& [from, to] : windows)
      if (t >= from && t <= to) return true;
    return false;
  };
  double cutter_stop_time = 1e300;
  Motion motion;
  std::vector<std::pair<double, double>> pilot_x;  // (x, mass)
  double pilot_vz_sum = 0.0, pilot_mass = 0.0;
  double fill_top_at_cut_end = -std::numeric_limits<double>::infinity();
  double peak_riding = 0.0;  // kg held on the lips or over the slot during the cut
  double riding_sum = 0.0;
  int64_t riding_samples = 0;
  VtkSeries vtk(p.vtk_directory, p.vtk_interval_s, p.vtk_format);
  const double estimated_end =
      1.2 + p.cuts * ((2.0 * reach + 0.15) / speed + 2.0 * speed / p.acceleration_m_s2) +
      p.drain_time_s * 0.3;

  auto cutter_x = [&](double t) { return x_park + (cutter_triggered ? motion.Progress(t) : 0.0); };
  auto in_body = [&](const Vec3& x, double r, double xc) {
    if (std::abs(x.x() - xc) >= shape.half_aperture || std::abs(x.y()) >= shape.half_length)
      return false;
    const double bottom = -shape.depth + (shape.half_length - x.y()) * (shape.low_z + shape.depth) /
                                             (2.0 * shape.half_length);
    return x.z() < 0.0 && x.z() > bottom - r;
  };

  // The ParaView frames (docs/cutter.md): each particle's fate as tallied so far, and the
  // particles taken out of the simulation, drawn where they left it, the sample riding on
  // in the receptacle. Bookkeeping for the output only: the simulation never sees it.
  std::vector<uint8_t> held_at_end;  // by id, set by the final accounting
  std::vector<RetiredParticle> retired;
  std::vector<double> retired_cutter_x;  // where the cutter was when each was taken out
  std::vector<double> ore_diameter_mm;   // the user's sizes, before particle_scale
  for (const SizeGroup& g : params.ore.groups) ore_diameter_mm.push_back(g.diameter_mm);
  auto tally_of = [&](uint32_t id) {
    ParticleTally t;
    t.in_lot = in_lot[id] != 0;
    switch (fate[id]) {
      case Fate::kActive:
        t.fate = t.in_lot ? ParticleFate::kLot : ParticleFate::kInFlight;
        break;
      case Fate::kSample:
        t.fate = id < held_at_end.size() && held_at_end[id] ? ParticleFate::kHeld
                                                            : ParticleFate::kSample;
        break;
      case Fate::kReject:
        t.fate = ParticleFate::kReject;
        break;
      case Fate::kLeft:
        t.fate = ParticleFate::kLeft;
        break;
    }
    return t;
  };
  auto retire = [&](const RemovedParticle& r) {
    retired.push_back({r.id, r.size_group, r.material, r.radius, r.position, r.velocity,
                       r.angular_velocity, tally_of(r.id)});
    retired_cutter_x.push_back(cutter_x(r.time));
  };
  auto write_frame = [&]() -> absl::Status {
    std::vector<RetiredParticle> shown = retired;
    const double xc = cutter_x(sim.time());
    for (size_t k = 0; k < shown.size(); ++k) {
      if (shown[k].tally.fate == ParticleFate::kSample)
        shown[k].position.x() += xc - retired_cutter_x[k];
    }
    ParticleFrameExtras extras;
    extras.tally = tally_of;
    extras.ore_diameter_mm = ore_diameter_mm;
    extras.retired = &shown;
    return vtk.Write(sim, extras);
  };

  int64_t peak = 0;
  for (;;) {
    if (absl::Status s = sim.Run(check_every); !s.ok()) return s;
    const double t = sim.time();
    const double xc = cutter_x(t);
    const ParticleStore& ps = sim.particles();
    peak = std::max<int64_t>(peak, ps.size());
    std::vector<uint32_t> absorb;
    double max_speed_sq = 0.0;
    for (size_t k = 0; k < ps.size(); ++k) {
      const uint32_t id = ps.id[k];
      if (fate[id] != Fate::kActive) continue;
      const Vec3& x = ps.position[k];
      const uint8_t g = ps.size_group[k];
      if (mouth[id] == MouthPrediction::kNone && last_z[id] > mouth_plane_z &&
          x.z() <= mouth_plane_z) {
        const Vec3& v = ps.velocity[k];
        const double g_half = 0.5 * kStandardGravity;
        // z + vz tau - g tau^2 / 2 = 0, the root ahead (vz <= 0 while falling through).
        const double tau =
            (v.z() + std::sqrt(v.z() * v.z() + 4.0 * g_half * x.z())) / (2.0 * g_half);
        const double offset = x.x() + v.x() * tau - cutter_x(t + tau);
        const double y_at_lips = x.y() + v.y() * tau;
        if (std::abs(offset) < shape.half_aperture && std::abs(y_at_lips) < shape.half_length) {
          // Counted as turned away until it passes between the lips.
          ++ballistic[g];
          if (std::abs(offset) > shape.half_aperture - ps.radius[k]) {
            mouth[id] = MouthPrediction::kInsideEdgeBand;
            ++turned_away_at_edges[g];
          } else {
            mouth[id] = MouthPrediction::kInsideClear;
            ++turned_away_in_clear[g];
          }
        } else {
          mouth[id] = MouthPrediction::kOutside;
        }
      }
      const bool down_through_lip_plane = last_z[id] > 0.0f && x.z() <= 0.0;
      if (down_through_lip_plane && !crossed[id]) {
        crossed[id] = 1;
        if (first_arrival < 0.0) first_arrival = t;
        if (in_window(t)) {
          ++lot[g];
          in_lot[id] = 1;
        }
        if (t >= pilot_start && t < pilot_end && pilot_start >= 0.0) {
          pilot_x.push_back({x.x(), ps.mass[k]});
          pilot_vz_sum += -ps.velocity[k].z() * ps.mass[k];
          pilot_mass += ps.mass[k];
        }
      }
      // Any passage between the lips delimits: a particle that first crossed on a lip face
      // and bounced back over the slot is taken through it all the same.
      if (down_through_lip_plane && !entered[id] && std::abs(x.x() - xc) < shape.half_aperture &&
          std::abs(x.y()) < shape.half_length) {
        entered[id] = 1;
        ++delimited[g];
        switch (mouth[id]) {
          case MouthPrediction::kInsideEdgeBand:
            --turned_away_at_edges[g];
            break;
          case MouthPrediction::kInsideClear:
            --turned_away_in_clear[g];
            break;
          case MouthPrediction::kOutside:
          case MouthPrediction::kNone:  // fed below the mouth plane: not predicted
            ++gained[g];
            break;
        }
      }
      last_z[id] = static_cast<float>(x.z());
      max_speed_sq = std::max(max_speed_sq, ps.velocity[k].squaredNorm());
      if (entered[id] && x.y() <= -shape.half_length && x.z() < shape.low_z + shape.outlet_height &&
          std::abs(x.x() - xc) < shape.half_aperture + 0.02 + ps.radius[k]) {
        fate[id] = Fate::kSample;  // in the receptacle
        ++sample[g];
        absorb.push_back(id);
        continue;
      }
      if (crossed[id] && x.z() < -d_max && !in_body(x, ps.radius[k], xc)) {
        const bool below_lips = x.z() < -shape.lip_dz - d_max;
        const bool beside =
            std::abs(x.x() - xc) > reach + d_max || std::abs(x.y()) > shape.half_length + d_max;
        if (below_lips || beside) {
          fate[id] = Fate::kReject;
          ++reject[g];
          absorb.push_back(id);
        }
      }
    }
    if (in_window(t)) {
      // Material carried along on the lips or bridging the slot while the cutter is in the
      // stream: what keeps the stream from falling into it.
      const Vec3 cutter_velocity = sim.walls()[cutter_wall].linear_velocity;
      double riding = 0.0;
      for (size_t k = 0; k < ps.size(); ++k) {
        if (fate[ps.id[k]] != Fate::kActive) continue;
        const Vec3& x = ps.position[k];
        if (std::abs(x.x() - xc) < reach + ps.radius[k] && std::abs(x.y()) < shape.half_length &&
            x.z() > -shape.lip_dz - ps.radius[k] && x.z() < 2.0 * d_max &&
            !in_body(x, ps.radius[k], xc) && (ps.velocity[k] - cutter_velocity).norm() < 0.1) {
          riding += ps.mass[k];
        }
      }
      peak_riding = std::max(peak_riding, riding);
      riding_sum += riding;
      ++riding_samples;
    }
    if (windows_closed < windows.size() && t >= windows[windows_closed].second) {
      // The settled fill at the end of each stroke; overflow is judged on the highest.
      ++windows_closed;
      for (size_t k = 0; k < ps.size(); ++k) {
        if (fate[ps.id[k]] == Fate::kActive && in_body(ps.position[k], ps.radius[k], xc) &&
            ps.velocity[k].norm() < 0.1) {
          fill_top_at_cut_end = std::max(fill_top_at_cut_end, ps.position[k].z() + ps.radius[k]);
        }
      }
    }
    sim.RemoveParticles(absorb);
    for (const RemovedParticle& r : sim.removed()) {
      if (fate[r.id] == Fate::kActive) {
        fate[r.id] = Fate::kLeft;
        ++left[r.size_group];
      }
      if (vtk.enabled()) retire(r);
    }
    sim.ClearRemoved();

    if (vtk.Due(sim)) {
      if (absl::Status s = write_frame(); !s.ok()) return s;
    }

    // The pilot: once the stream has reached the lip plane and settled into its path.
    if (first_arrival >= 0.0 && pilot_start < 0.0) {
      pilot_start = first_arrival + 0.08;
      pilot_end = pilot_start + 0.05;
    }
    if (!cutter_triggered && pilot_end > 0.0 && t >= pilot_end) {
      if (pilot_x.size() < 10) {
        return absl::InternalError(absl::StrFormat(
            "pilot window [%g, %g] s: only %d particles crossed the lip plane; the stream did "
            "not establish",
            pilot_start, pilot_end, pilot_x.size()));
      }
      result.stream_x_min_m = Quantile(pilot_x, 0.005);
      result.stream_x_max_m = Quantile(pilot_x, 0.995);
      result.stream_speed_m_s = pilot_vz_sum / pilot_mass;
      // Cruise from the leading lip's outer edge reaching the stream to the trailing
      // lip's outer edge leaving it; accelerate and decelerate outside.
      const double cruise_from = result.stream_x_min_m - clearance - reach;  // cutter centre
      const double cruise_to = result.stream_x_max_m + clearance + reach;
      const double approach = cruise_from - x_park;
      if (approach < accel_distance) {
        *park_shortfall_m = accel_distance - approach;
        return absl::FailedPreconditionError(absl::StrFormat(
            "the stream reaches x=%g m, upstream of where the cutter could be at full speed "
            "(x=%g m); move the flap (flap_distance_m=%g) downstream",
            result.stream_x_min_m, x_park + accel_distance + reach + clearance, p.flap_distance_m));
      }
      const double total = cruise_to - x_park + accel_distance;
      // Start so that the cutter reaches cruise_from at full speed without waiting long.
      motion = CutterMotion(t, speed, p.acceleration_m_s2, total);
      motion.passes = p.cuts;
      motion.dwell = kReversalDwell;
      if (absl::Status s = sim.SetWallMotion(cutter_wall, motion); !s.ok()) return s;
      cutter_triggered = true;
      const double stroke_period = motion.LegDuration() + kReversalDwell;
      const double x_cruise_forth = x_park + accel_distance;  // full speed reached, stroke 1
      const double x_cruise_back = x_park + total - accel_distance;
      for (int k = 0; k < p.cuts; ++k) {
        const double t_cruise = t + k * stroke_period + speed / p.acceleration_m_s2;
        const double leading = result.stream_x_min_m - shape.half_aperture;
        const double trailing = result.stream_x_max_m + shape.half_aperture;
        if (k % 2 == 0) {
          windows.push_back({t_cruise + (leading - x_cruise_forth) / speed,
                             t_cruise + (trailing - x_cruise_forth) / speed});
        } else {
          windows.push_back({t_cruise + (x_cruise_back - trailing) / speed,
                             t_cruise + (x_cruise_back - leading) / speed});
        }
      }
      cut_start = windows.front().first;
      cut_end = windows.back().second;
      cutter_stop_time = t + p.cuts * stroke_period - kReversalDwell;
      feed_stop = cut_end - first_arrival + 0.1;
      result.cut_start_s = cut_start;
      result.cut_end_s = cut_end;
      spdlog::info(
          "cutter: stream at the lip plane x = {:.3f} .. {:.3f} m, {:.2f} m/s down; {} cut{} "
          "from t = {:.3f} s to {:.3f} s",
          result.stream_x_min_m, result.stream_x_max_m, result.stream_speed_m_s, p.cuts,
          p.cuts == 1 ? "" : "s", cut_start, cut_end);
    }

    // Feed the belt.
    if (t < feed_stop) {
      while (t >= next_batch && next_batch < feed_stop) {
        std::vector<std::pair<Vec3, double>> obstacles;
        const double x_limit = -belt_length + 0.01 + batch_length + d_max;
        for (size_t k = 0; k < ps.size(); ++k) {
          if (ps.position[k].x() < x_limit) obstacles.push_back({ps.position[k], ps.radius[k]});
        }
        auto [batch, unplaced] = make_batch(obstacles);
        if (unplaced > 0) {
          return absl::InternalError(absl::StrFormat(
              "feed at t=%g s: %d particles found no place on the belt; feed_t_h=%g is more "
              "than this belt (belt_speed_m_s=%g) can carry in a %g m deep bed",
              t, unplaced, p.feed_t_h, p.belt_speed_m_s, batch_height));
        }
        for (const ParticleInit& init : batch) {
          ++inserted[init.size_group];
          fate.push_back(Fate::kActive);
          crossed.push_back(0);
          entered.push_back(0);
          in_lot.push_back(0);
          mouth.push_back(MouthPrediction::kNone);
          last_z.push_back(static_cast<float>(init.position.z()));
        }
        if (absl::Status s = sim.AddParticles(batch); !s.ok()) return s;
        next_batch += batch_dt;
      }
    }

    if (progress) progress(std::min(0.99, t / estimated_end));
    if (sim.step_count() % (200 * check_every) == 0) {
      spdlog::debug(
          "cutter: t = {:.4f} s, {} particles, {} neighbour builds, cutter at x = {:.3f} m", t,
          ps.size(), sim.neighbour_builds(), xc);
    }
    // Drain: the cutter has stopped and nothing moves any more, or the wait is over.
    if (t > cutter_stop_time && t > feed_stop + first_arrival) {
      if (run_end == 1e300) run_end = t + p.drain_time_s;
      if (max_speed_sq < 0.05 * 0.05 || t >= run_end) break;
    }
    if (t > 120.0) return absl::InternalError("cutter run passed 120 s of simulated time");
  }

  // Final accounting of what is still in the domain. Absorbed particles may still be
  // simulated (they leave at the next list rebuild); every particle still active must be.
  const ParticleStore& ps = sim.particles();
  const double xc = cutter_x(sim.time());
  const int64_t active_ids = std::count(fate.begin(), fate.end(), Fate::kActive);
  int64_t active_in_store = 0;
  for (size_t k = 0; k < ps.size(); ++k) active_in_store += fate[ps.id[k]] == Fate::kActive;
  std::vector<int64_t> in_flight(groups.size(), 0), on_lips(groups.size(), 0);
  double held_body = 0.0, held_lips = 0.0, draining = 0.0;
  held_at_end.assign(fate.size(), 0);
  for (size_t k = 0; k < ps.size(); ++k) {
    const uint32_t id = ps.id[k];
    if (fate[id] != Fate::kActive) continue;  // absorbed at the last check
    const Vec3& x = ps.position[k];
    const uint8_t g = ps.size_group[k];
    if (in_body(x, ps.radius[k], xc)) {
      // Sample either way; held only if it has come to rest (it would not drain).
      fate[id] = Fate::kSample;
      ++sample[g];
      if (ps.velocity[k].norm() < 0.05) {
        ++held[g];
        held_at_end[id] = 1;
        held_body += particle_mass[g];
      } else {
        draining += particle_mass[g];
      }
    } else {
      ++in_flight[g];
      if (std::abs(x.x() - xc) < reach + ps.radius[k] &&
          std::abs(x.y()) < shape.half_length + ps.radius[k] &&
          x.z() > -shape.lip_dz - ps.radius[k] && x.z() < 2.0 * d_max) {
        ++on_lips[g];
        held_lips += particle_mass[g];
      }
    }
  }

  // Tallies, Eq. 1, the ideal increment, the grade bias and the mass balance.
  double window = 0.0;  // total time the aperture spent over the stream
  for (const auto& [from, to] : windows) window += to - from;
  // The ideal composite: Q W / V for each of the cuts, with Q the lot's mass flow.
  const double ideal_per_kg_s = p.cuts * (2.0 * shape.half_aperture) / speed;
  double lot_total = 0.0, sample_total = 0.0, lot_grade = 0.0, sample_grade = 0.0;
  bool balance = true;
  std::string balance_note;
  for (size_t g = 0; g < groups.size(); ++g) {
    GroupTally t;
    t.ore_diameter_mm = params.ore.groups[g].diameter_mm;
    t.simulated_diameter_mm = groups[g].diameter_mm;
    t.particle_mass_kg = particle_mass[g];
    t.grade_g_t = groups[g].grade_g_t;
    t.inserted_count = inserted[g];
    t.lot_count = lot[g];
    t.sample_count = sample[g];
    t.delimited_count = delimited[g];
    t.ballistic_count = ballistic[g];
    t.turned_away_at_edges_count = turned_away_at_edges[g];
    t.turned_away_in_clear_count = turned_away_in_clear[g];
    t.gained_count = gained[g];
    t.sample_held_count = held[g];
    t.reject_count = reject[g];
    t.left_count = left[g];
    t.in_flight_count = in_flight[g];
    t.on_lips_count = on_lips[g];
    t.lot_mass_kg = lot[g] * particle_mass[g];
    t.sample_mass_kg = sample[g] * particle_mass[g];
    lot_total += t.lot_mass_kg;
    sample_total += t.sample_mass_kg;
    lot_grade += t.lot_mass_kg * t.grade_g_t;
    sample_grade += t.sample_mass_kg * t.grade_g_t;
    const int64_t accounted = t.sample_count + t.reject_count + t.left_count + t.in_flight_count;
    if (accounted != t.inserted_count) {
      balance = false;
      balance_note += fmt::format(
          "group {} ({} mm): inserted {} but sample + reject + left + in "
          "flight = {}; ",
          g + 1, t.ore_diameter_mm, t.inserted_count, accounted);
    }
    result.groups.push_back(t);
  }
  if (active_ids != active_in_store) {
    balance = false;
    balance_note += fmt::format("{} particles were never removed but only {} are still simulated; ",
                                active_ids, active_in_store);
  }
  result.lot_mass_kg = lot_total;
  result.sample_mass_kg = sample_total;
  result.ideal_increment_kg = window > 0.0 ? lot_total / window * ideal_per_kg_s : 0.0;
  for (GroupTally& t : result.groups) {
    t.lot_percent = lot_total > 0 ? 100.0 * t.lot_mass_kg / lot_total : 0.0;
    t.sample_percent = sample_total > 0 ? 100.0 * t.sample_mass_kg / sample_total : 0.0;
    t.extraction_pct = t.lot_percent > 0 ? 100.0 * t.sample_percent / t.lot_percent : 0.0;
    const double ideal = window > 0 ? t.lot_mass_kg / window * ideal_per_kg_s : 0.0;
    t.ideal_mass_kg = ideal;
    t.absolute_extraction_pct = ideal > 0 ? 100.0 * t.sample_mass_kg / ideal : 0.0;
    const double delimited_kg = t.delimited_count * t.particle_mass_kg;
    t.delimitation_pct = ideal > 0 ? 100.0 * delimited_kg / ideal : 0.0;
    // Undefined, not 0 %, when nothing was delimited: the cutter lost nothing it took. A
    // group's particles weigh alike, so the ratio of counts is the ratio of masses, and a
    // cutter that kept all it delimited reads 100 exactly, not 100.00000000000001.
    t.retention_pct = t.delimited_count > 0
                          ? 100.0 * static_cast<double>(t.sample_count) / t.delimited_count
                          : std::numeric_limits<double>::quiet_NaN();
  }
  result.lot_grade_g_t = lot_total > 0 ? lot_grade / lot_total : 0.0;
  result.sample_grade_g_t = sample_total > 0 ? sample_grade / sample_total : 0.0;
  result.grade_bias_pct =
      result.lot_grade_g_t > 0
          ? 100.0 * (result.sample_grade_g_t - result.lot_grade_g_t) / result.lot_grade_g_t
          : 0.0;
  result.held_in_cutter_kg = held_body;
  result.draining_kg = draining;
  result.held_on_lips_kg = held_lips;
  result.held_mass_kg = held_body + held_lips;
  result.peak_held_on_lips_kg = peak_riding;
  result.mean_held_on_lips_kg = riding_samples > 0 ? riding_sum / riding_samples : 0.0;
  result.obstructed = result.held_mass_kg > 0.05 * result.ideal_increment_kg ||
                      result.mean_held_on_lips_kg > 0.02 * result.ideal_increment_kg;
  result.overflowed = fill_top_at_cut_end > -d_max;
  result.mass_balance_ok = balance;
  result.cuts = p.cuts;
  result.lot_window_s = window;
  result.mass_balance_note = balance ? "every inserted particle accounted for" : balance_note;
  for (int64_t n : inserted) result.particles_inserted += n;
  result.steps = sim.step_count();
  result.peak_particles = peak;
  result.simulated_time_s = sim.time();
  result.wall_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();

  // The closing frame: every particle with its final fate.
  if (vtk.enabled()) {
    if (absl::Status s = write_frame(); !s.ok()) return s;
  }
  absl::StatusOr<std::vector<std::string>> pvd_files = vtk.Finish();
  if (!pvd_files.ok()) return pvd_files.status();
  result.files_written = std::move(*pvd_files);
  if (progress) progress(1.0);
  return result;
}

}  // namespace

absl::StatusOr<CutterResult> RunCutter(const CutterParams& params,
                                       const std::function<void(double)>& progress) {
  if (absl::Status s = ValidateCutter(params); !s.ok()) return s;
  double shortfall = 0.0;
  absl::StatusOr<CutterResult> first = RunCutterParked(params, progress, 0.0, &shortfall);
  if (first.ok() || shortfall <= 0.0) return first;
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

absl::StatusOr<std::vector<PooledGroupTally>> PoolCutterRuns(
    const std::vector<CutterResult>& runs) {
  std::vector<PooledGroupTally> pooled;
  if (runs.empty()) return pooled;
  const size_t n_groups = runs.front().groups.size();
  pooled.resize(n_groups);
  double lot_all_kg = 0.0, sample_all_kg = 0.0;
  for (size_t k = 0; k < runs.size(); ++k) {
    const CutterResult& run = runs[k];
    if (run.groups.size() != n_groups)
      return absl::InvalidArgumentError(absl::StrFormat(
          "pooling cutter runs: run %d has %d size groups, run 0 has %d", k, run.groups.size(),
          n_groups));
    for (size_t g = 0; g < n_groups; ++g) {
      const GroupTally& t = run.groups[g];
      PooledGroupTally& p = pooled[g];
      if (k == 0) {
        p.ore_diameter_mm = t.ore_diameter_mm;
        p.simulated_diameter_mm = t.simulated_diameter_mm;
      }
      if (t.ore_diameter_mm != p.ore_diameter_mm)
        return absl::InvalidArgumentError(absl::StrFormat(
            "pooling cutter runs: group %d of run %d is %g mm, of run 0 %g mm", g, k,
            t.ore_diameter_mm, p.ore_diameter_mm));
      p.lot_count += t.lot_count;
      p.delimited_count += t.delimited_count;
      p.sample_count += t.sample_count;
      p.ballistic_count += t.ballistic_count;
      p.turned_away_at_edges_count += t.turned_away_at_edges_count;
      p.turned_away_in_clear_count += t.turned_away_in_clear_count;
      p.gained_count += t.gained_count;
      p.lot_mass_kg += t.lot_mass_kg;
      p.sample_mass_kg += t.sample_mass_kg;
    }
    lot_all_kg += run.lot_mass_kg;
    sample_all_kg += run.sample_mass_kg;
  }
  for (PooledGroupTally& p : pooled) {
    p.extraction_pct = p.lot_mass_kg > 0 && sample_all_kg > 0
                           ? 100.0 * (p.sample_mass_kg / sample_all_kg) / (p.lot_mass_kg / lot_all_kg)
                           : 0.0;
    p.retention_pct = p.delimited_count > 0
                          ? 100.0 * static_cast<double>(p.sample_count) / p.delimited_count
                          : std::numeric_limits<double>::quiet_NaN();
  }
  return pooled;
}

}  // namespace dem::scenario
