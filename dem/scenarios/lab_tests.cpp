#include "dem/scenarios/lab_tests.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numeric>
#include <tuple>

#include "absl/strings/str_format.h"
#include "dem/io/particle_output.h"
#include "dem/simulation.h"
#include "fmt/format.h"
#include "spdlog/spdlog.h"

namespace dem::scenario {
namespace {

// Solid fraction assumed when sizing the fill: a little above what a poured, settled
// polydisperse bed reaches (about 0.6), so the strike-off always has a surplus to remove.
constexpr double kFillSolidFraction = 0.66;
// Random sequential addition jams near this solid fraction; the placement region is made
// tall enough for the fill at it.
constexpr double kPlacementSolidFraction = 0.30;
constexpr double kFlowedFraction = 0.05;
constexpr double kCheckInterval = 1e-3;  // s between settle and flow checks

// One lab test after its preset is applied: the walls, where the fill goes, what moves.
struct Apparatus {
  std::vector<Wall> walls;
  size_t moving_wall = 0;
  Motion action;
  double action_duration = 0.0;  // s from the start of the action until it is clear
  Vec3 fill_min, fill_max;       // bounding box of the fill region (without its top)
  std::function<bool(const Vec3&, double)> inside;  // a centre of radius r lies in the fill
  double floor_z = 0.0, fill_top_z = 0.0;           // fill from floor_z to fill_top_z
  double fill_volume = 0.0;                         // m^3
  std::pair<Vec3, Vec3> domain;
  // Whether a particle at x is still in the apparatus (what runs off the shear box's floor
  // falls on to a tray and takes no part in settling).
  std::function<bool(const Vec3&)> in_apparatus = [](const Vec3&) { return true; };
  double lower_half_width = 0.0;  // draw-down lower box, m
};

// The attractive force f the ore's model uses: the shortcut, the spec's value or the
// effect's default. NotFound for a model without it.
absl::StatusOr<double> AttractiveForce(const OreModel& ore) {
  if (ore.attractive_force) return *ore.attractive_force;
  absl::StatusOr<ModelSpec> model = ParseModelOrName(ore.model_spec);
  if (!model.ok()) return model.status();
  absl::StatusOr<std::pair<EffectUse*, int>> param = FindModelParamByRole(*model, kAttractiveForce);
  if (!param.ok()) return absl::NotFoundError("no attractive force in the model");
  const auto& given = param->first->given;
  const auto it = given.find(param->second);
  return it != given.end() ? it->second : param->first->info().params[param->second].default_value;
}

double LargestDiameter(const std::vector<SizeGroup>& groups) {
  double d = 0.0;
  for (const SizeGroup& g : groups) d = std::max(d, g.diameter_mm * 1e-3);
  return d;
}

Motion Translation(double start, const Vec3& direction, double speed, double distance) {
  Motion m;
  m.kind = Motion::Kind::kTranslation;
  m.start_time = start;
  m.direction = direction;
  m.speed = speed;
  m.distance = distance;
  return m;
}

// Walls rise `wall_height` above the floor of the fill region, so that the loose fill
// placed above the apparatus height cannot spill over before it settles; the strike-off
// then levels it at the apparatus height. (Cylinder and shear box stand on z = 0.)
Apparatus LiftingCylinder(const LabTestParams& p, double d_max, double wall_height) {
  Apparatus a;
  const double r = p.cylinder_diameter_m / 2.0;
  a.walls.push_back(MakePlane("base_plate", Vec3::Zero(), Vec3::UnitZ(), kSteel));
  // 64 facets: the flats lie within 0.12 % of the radius of the circle.
  a.walls.push_back(MakeCylinder("cylinder", Vec3::Zero(), r, wall_height, 64, kSteel));
  a.moving_wall = 1;
  a.fill_top_z = p.fill_fraction * p.cylinder_height_m;
  const double lift = a.fill_top_z + d_max;  // the cylinder's lower rim clears the fill
  a.action = Translation(0.0, Vec3::UnitZ(), p.lift_speed_m_s, lift);
  a.action_duration = lift / p.lift_speed_m_s;
  a.fill_min = Vec3(-r, -r, 0.0);
  a.fill_max = Vec3(r, r, a.fill_top_z);
  const double facet_inradius = r * std::cos(M_PI / 64.0);
  a.inside = [facet_inradius](const Vec3& c, double radius) {
    return std::hypot(c.x(), c.y()) + radius < facet_inradius && c.z() > radius;
  };
  a.fill_volume = M_PI * r * r * a.fill_top_z;
  const double reach = std::max(0.6, 8.0 * r);
  a.domain = {Vec3(-reach, -reach, -0.05), Vec3(reach, reach, wall_height + 1.0)};
  return a;
}

// Box x in [0, L], y in [-W/2, W/2]; the flap is its wall at x = L and the floor ends
// there, so what flows out falls off the edge (into a tray below the domain).
Apparatus ShearBox(const LabTestParams& p, double width, double d_max, double wall_height) {
  Apparatus a;
  const double l = p.shear_box_length_m, hw = width / 2.0;
  a.walls.push_back(MakeRectangle("floor", {0, -hw, 0}, {l, 0, 0}, {0, width, 0}, kSteel));
  a.walls.push_back(
      MakeRectangle("back_wall", {0, -hw, 0}, {0, width, 0}, {0, 0, wall_height}, kSteel));
  a.walls.push_back(
      MakeRectangle("side_left", {0, -hw, 0}, {l, 0, 0}, {0, 0, wall_height}, kSteel));
  a.walls.push_back(
      MakeRectangle("side_right", {0, hw, 0}, {l, 0, 0}, {0, 0, wall_height}, kSteel));
  a.walls.push_back(MakeRectangle("flap", {l, -hw, 0}, {0, width, 0}, {0, 0, wall_height}, kSteel));
  a.moving_wall = 4;
  a.fill_top_z = p.fill_fraction * p.shear_box_height_m;
  const double lift = a.fill_top_z + d_max;
  a.action = Translation(0.0, Vec3::UnitZ(), p.flap_speed_m_s, lift);
  a.action_duration = lift / p.flap_speed_m_s;
  a.fill_min = Vec3(0, -hw, 0);
  a.fill_max = Vec3(l, hw, a.fill_top_z);
  a.inside = [](const Vec3&, double) { return true; };
  a.in_apparatus = [l](const Vec3& x) { return x.x() <= l; };
  a.fill_volume = l * width * a.fill_top_z;
  a.domain = {Vec3(-0.1, -hw - 0.1, -0.1), Vec3(l + 1.0, hw + 0.1, wall_height + 1.0)};
  return a;
}

// Lower box x in [-L2/2, L2/2], y in [-W2/2, W2/2], z in [0, H2]; the upper box stands on
// it, its floor at z = H2 with a slot |x| < opening/2 across its width, closed by a
// trapdoor that drops away through the lower box.
Apparatus DrawDown(const LabTestParams& p, double width, double wall_height) {
  Apparatus a;
  const double l = p.upper_box_length_m, hw = width / 2.0, zu = p.lower_box_height_m;
  const double slot = p.opening_fraction * l / 2.0;  // half width of the opening
  // A narrowed upper box stands on a lower box narrowed in proportion.
  const double l2 = p.lower_box_length_m,
               hw2 = width * p.lower_box_width_m / p.upper_box_width_m / 2.0;
  a.lower_half_width = hw2;
  const double top = zu + wall_height;
  a.walls.push_back(MakeBox("lower_box", {-l2 / 2, -hw2, 0}, {l2 / 2, hw2, zu}, kSteel, true));
  Wall upper =
      MakeRectangle("upper_box", {-l / 2, -hw, zu}, {l / 2 - slot, 0, 0}, {0, width, 0}, kSteel);
  AppendMesh(upper,
             MakeRectangle("", {slot, -hw, zu}, {l / 2 - slot, 0, 0}, {0, width, 0}, kSteel));
  AppendMesh(upper, MakeRectangle("", {-l / 2, -hw, zu}, {0, width, 0}, {0, 0, top - zu}, kSteel));
  AppendMesh(upper, MakeRectangle("", {l / 2, -hw, zu}, {0, width, 0}, {0, 0, top - zu}, kSteel));
  AppendMesh(upper, MakeRectangle("", {-l / 2, -hw, zu}, {l, 0, 0}, {0, 0, top - zu}, kSteel));
  AppendMesh(upper, MakeRectangle("", {-l / 2, hw, zu}, {l, 0, 0}, {0, 0, top - zu}, kSteel));
  a.walls.push_back(upper);
  a.walls.push_back(
      MakeRectangle("trapdoor", {-slot, -hw, zu}, {2 * slot, 0, 0}, {0, width, 0}, kSteel));
  a.moving_wall = 2;
  // It drops below the lower box's floor (walls do not meet walls), ahead of the material:
  // at 3 m/s it is 0.25 m down before free fall has taken the fill 35 mm.
  const double drop = zu + 0.05;
  a.action = Translation(0.0, -Vec3::UnitZ(), p.trapdoor_speed_m_s, drop);
  a.action_duration = drop / p.trapdoor_speed_m_s;
  a.floor_z = zu;
  a.fill_top_z = zu + p.fill_fraction * p.upper_box_height_m;
  a.fill_min = Vec3(-l / 2, -hw, zu);
  a.fill_max = Vec3(l / 2, hw, a.fill_top_z);
  a.inside = [zu](const Vec3& c, double radius) { return c.z() > zu + radius; };
  a.fill_volume = l * width * (a.fill_top_z - zu);
  a.domain = {Vec3(-l2 / 2 - 0.1, -hw2 - 0.1, -0.05), Vec3(l2 / 2 + 0.1, hw2 + 0.1, top + 1.0)};
  return a;
}

// Pools the fits of several measurements of one angle (both slopes of a box) into one.
AngleMeasurement Pool(const std::vector<AngleMeasurement>& parts) {
  AngleMeasurement pooled;
  std::vector<double> angles;
  pooled.min_r_squared = std::numeric_limits<double>::quiet_NaN();
  int pieces = 0;
  for (const AngleMeasurement& m : parts) {
    pieces += static_cast<int>(m.fits.size());
    for (const LineFit& f : m.fits) {
      pooled.fits.push_back(f);
      if (std::isnan(f.angle_deg)) continue;
      angles.push_back(f.angle_deg);
      if (std::isnan(pooled.min_r_squared) || f.r_squared < pooled.min_r_squared)
        pooled.min_r_squared = f.r_squared;
    }
    if (!m.note.empty()) pooled.note += (pooled.note.empty() ? "" : "; ") + m.note;
  }
  pooled.sectors_used = static_cast<int>(angles.size());
  if (angles.empty()) {
    pooled.angle_deg = pooled.spread_deg = std::numeric_limits<double>::quiet_NaN();
    return pooled;
  }
  double sum = 0.0;
  for (double a : angles) sum += a;
  pooled.angle_deg = sum / angles.size();
  double ss = 0.0;
  for (double a : angles) ss += (a - pooled.angle_deg) * (a - pooled.angle_deg);
  pooled.spread_deg = angles.size() > 1 ? std::sqrt(ss / (angles.size() - 1)) : 0.0;
  pooled.valid = 2 * pooled.sectors_used >= pieces;
  if (pooled.valid) pooled.note.clear();
  return pooled;
}

// The particles of a surface: those `keep` selects, less any still flying or rolling
// down (faster than `moving`), which would stand above the bed they are crossing.
std::vector<SurfaceParticle> Surface(const ParticleStore& ps,
                                     const std::function<bool(const Vec3&)>& keep, double moving) {
  std::vector<SurfaceParticle> out;
  for (size_t k = 0; k < ps.size(); ++k) {
    if (keep(ps.position[k]) && ps.velocity[k].norm() <= moving) {
      out.push_back({ps.position[k], ps.radius[k]});
    }
  }
  return out;
}

// Slope measurements of a planar surface between side walls y = +-half_width,
// descending along `downhill` over along coordinates [along_min, along_max].
absl::StatusOr<AngleMeasurement> Slope(const std::vector<SurfaceParticle>& surface,
                                       const Vec3& downhill, double along_min, double along_max,
                                       double half_width, double floor_z, double d_max,
                                       double bin_width = 0.0) {
  SlopeOptions o;
  o.downhill = downhill;
  o.across = Vec3::UnitY();
  o.across_min = -half_width;
  o.across_max = half_width;
  o.wall_margin = 2.0 * d_max;
  // Slices two largest diameters wide: narrower ones hold too few surface particles.
  o.slices = std::clamp(static_cast<int>((2.0 * half_width - 4.0 * d_max) / (2.0 * d_max)), 1, 8);
  o.floor_z = floor_z;
  o.along_min = along_min;
  o.along_max = along_max;
  o.bin_width = bin_width;
  return MeasureSlopeAngle(surface, o);
}

}  // namespace

const char* LabTestName(LabTest test) {
  switch (test) {
    case LabTest::kLiftingCylinder:
      return "lifting_cylinder";
    case LabTest::kShearBox:
      return "shear_box";
    case LabTest::kDrawDown:
      return "draw_down";
  }
  return "?";
}

absl::StatusOr<LabTest> ParseLabTest(const std::string& name) {
  for (LabTest t : {LabTest::kLiftingCylinder, LabTest::kShearBox, LabTest::kDrawDown}) {
    if (name == LabTestName(t)) return t;
  }
  return absl::InvalidArgumentError(absl::StrFormat(
      "test=\"%s\" is not a lab test; allowed: lifting_cylinder, shear_box, draw_down", name));
}

std::vector<std::string> LabTestAngleNames(LabTest test) {
  switch (test) {
    case LabTest::kLiftingCylinder:
      return {"repose_angle"};
    case LabTest::kShearBox:
      return {"internal_friction_angle"};
    case LabTest::kDrawDown:
      return {"internal_friction_angle", "repose_angle"};
  }
  return {};
}

absl::Status ValidateLabTest(const LabTestParams& p) {
  const std::tuple<const char*, double, double, double, const char*> checks[] = {
      {"cylinder_diameter_m", p.cylinder_diameter_m, 0.01, 2.0, "m"},
      {"cylinder_height_m", p.cylinder_height_m, 0.01, 3.0, "m"},
      {"lift_speed_m_s", p.lift_speed_m_s, 1e-3, 10.0, "m/s"},
      {"shear_box_length_m", p.shear_box_length_m, 0.02, 3.0, "m"},
      {"shear_box_width_m", p.shear_box_width_m, 0.02, 3.0, "m"},
      {"shear_box_height_m", p.shear_box_height_m, 0.02, 3.0, "m"},
      {"upper_box_length_m", p.upper_box_length_m, 0.02, 3.0, "m"},
      {"upper_box_width_m", p.upper_box_width_m, 0.02, 3.0, "m"},
      {"upper_box_height_m", p.upper_box_height_m, 0.01, 3.0, "m"},
      {"opening_fraction", p.opening_fraction, 0.01, 0.9, "-"},
      {"lower_box_length_m", p.lower_box_length_m, 0.02, 3.0, "m"},
      {"lower_box_width_m", p.lower_box_width_m, 0.02, 3.0, "m"},
      {"lower_box_height_m", p.lower_box_height_m, 0.01, 3.0, "m"},
      {"flap_speed_m_s", p.flap_speed_m_s, 1e-3, 20.0, "m/s"},
      {"trapdoor_speed_m_s", p.trapdoor_speed_m_s, 0.5, 20.0, "m/s"},
      {"fill_fraction", p.fill_fraction, 0.0, 1.0, "-"},
      {"static_speed_m_s", p.static_speed_m_s, 1e-6, 1.0, "m/s"},
      {"static_hold_s", p.static_hold_s, 0.0, 10.0, "s"},
      {"max_settle_s", p.max_settle_s, 0.0, 60.0, "s"},
      {"finest_diameter_mm", p.finest_diameter_mm, 0.0, 100.0, "mm"},
      {"simulated_width_m", p.simulated_width_m, 0.0, 3.0, "m"},
      {"vtk_interval_s", p.vtk_interval_s, 1e-4, 10.0, "s"},
  };
  for (const auto& [name, value, lo, hi, unit] : checks) {
    if (absl::Status s = CheckRange(name, value, lo, hi, unit); !s.ok()) return s;
  }
  if (p.fill_fraction > 0.0 && p.fill_fraction < 0.05) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "fill_fraction=%g must be 0 (the preset's) or in [0.05, 1] -", p.fill_fraction));
  }
  if (p.threads < 0 || p.threads > 1024) {
    return absl::InvalidArgumentError(
        absl::StrFormat("threads=%d must be in [0, 1024] (0 = all cores)", p.threads));
  }
  if (p.lower_box_length_m < p.upper_box_length_m || p.lower_box_width_m < p.upper_box_width_m) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "lower box %g x %g m must be at least as long and wide as the upper box %g x %g m",
        p.lower_box_length_m, p.lower_box_width_m, p.upper_box_length_m, p.upper_box_width_m));
  }
  const double box_width = p.test == LabTest::kShearBox ? p.shear_box_width_m : p.upper_box_width_m;
  if (p.simulated_width_m > box_width) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "simulated_width_m=%g must not exceed the box width %g m", p.simulated_width_m, box_width));
  }
  absl::StatusOr<BoundModel> bound = BindOreModel(p.ore);
  if (!bound.ok()) return bound.status();
  const double d_max = LargestDiameter(p.ore.groups);
  const double narrowest = p.test == LabTest::kLiftingCylinder ? p.cylinder_diameter_m
                           : p.simulated_width_m > 0.0         ? p.simulated_width_m
                                                               : box_width;
  if (narrowest < 3.0 * d_max) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "the %s is %g m across, less than 3 largest particle diameters (%g m): it would arch",
        p.test == LabTest::kLiftingCylinder ? "cylinder" : "box", narrowest, 3.0 * d_max));
  }
  if (p.test == LabTest::kDrawDown && p.opening_fraction * p.upper_box_length_m < 3.0 * d_max) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "opening_fraction=%g gives a %g m opening; the paper's rule is at least 3 largest "
        "diameters (%g m)",
        p.opening_fraction, p.opening_fraction * p.upper_box_length_m, 3.0 * d_max));
  }
  return absl::OkStatus();
}

namespace {

// ---- Preset: what the scale changes, before anything is built ----------------------------

// A lab test as it runs: its parameters after the preset's changes, and the sizes they give.
struct Preset {
  LabTestParams p;
  double d_max = 0.0;  // largest simulated particle diameter, m
  double width = 0.0;  // between a box's side walls, m (the cylinder does not use it)
};

// Smoke and tiny trade the apparatus's accuracy for seconds (softer particles, a smaller
// shear box, half a cylinder); tiny then coarsens the fines further (docs/lab-tests.md).
bool ShortenedPreset(Scale scale) { return scale == Scale::kSmoke || scale == Scale::kTiny; }

// The fines dominate the particle count (the paper's 2.5 mm group is 25 % of the mass and
// 92 % of the particles) and set the time step: every group finer than the preset's
// finest diameter is coarsened to it, keeping its mass share.
void CoarsenFines(LabTestParams& p, std::vector<std::string>* changes) {
  const double finest = p.finest_diameter_mm > 0.0    ? p.finest_diameter_mm
                        : p.scale == Scale::kTiny     ? 13.3
                        : p.scale == Scale::kSmoke    ? 10.0
                        : p.scale == Scale::kStandard ? 6.3
                                                      : 0.0;
  double original_smallest = 1e9;
  for (const SizeGroup& g : p.ore.groups)
    original_smallest = std::min(original_smallest, g.diameter_mm);
  for (SizeGroup& g : p.ore.groups) {
    if (g.diameter_mm < finest) {
      changes->push_back(fmt::format("size group {:g} mm ({:g} % of the mass) coarsened to {:g} mm",
                                     g.diameter_mm, 100.0 * g.mass_fraction, finest));
      g.diameter_mm = finest;
    }
  }
  if (finest <= original_smallest) return;
  // The constant adhesion law pulls with f weights of the lighter particle, so coarsening
  // by k multiplies each bond by k^3 and the bulk cohesive stress (bond / d^2) by k: a
  // coarsened cohesive ore stands as a plug in the cylinder. f / k keeps the cohesive
  // stress of the finest particles' contacts, which are most of the contacts.
  const double k = finest / original_smallest;
  absl::StatusOr<double> f = AttractiveForce(p.ore);
  if (!f.ok()) return;
  p.ore.attractive_force = *f / k;
  changes->push_back(fmt::format(
      "attractive force f {:g} -> {:g} (/ {:.3g}, the finest group's coarsening): the bulk "
      "cohesive stress of the real ore is kept",
      *f, *p.ore.attractive_force, k));
}

// Smoke and tiny soften the particles and, for the shear box, halve the box.
void SmokeShortcuts(LabTestParams& p, std::vector<std::string>* changes) {
  if (!ShortenedPreset(p.scale)) return;
  if (p.ore.particle_youngs > 1e6) {
    // Quasi-static angles do not depend on the stiffness while overlaps stay small (here
    // below 0.3 % of a diameter); the time step grows as 1 / sqrt(E).
    changes->push_back(fmt::format("particle Young's modulus {:g} -> 1e+06 Pa (time step x {:.2f})",
                                   p.ore.particle_youngs, std::sqrt(p.ore.particle_youngs / 1e6)));
    p.ore.particle_youngs = 1e6;
  }
  if (p.test == LabTest::kShearBox) {
    // The box holds 12 000 smoke particles at its full size; its slope needs a fraction of
    // that length and height (13 largest diameters at half size).
    changes->push_back(fmt::format("shear box {:g} x {:g} m (length x height) -> {:g} x {:g} m",
                                   p.shear_box_length_m, p.shear_box_height_m,
                                   p.shear_box_length_m / 2.0, p.shear_box_height_m / 2.0));
    p.shear_box_length_m /= 2.0;
    p.shear_box_height_m /= 2.0;
  }
}

// The fill height and the settling criteria the user left to the preset.
void FillAndSettleDefaults(LabTestParams& p, std::vector<std::string>* changes) {
  const bool cylinder = p.test == LabTest::kLiftingCylinder;
  const bool shortened = ShortenedPreset(p.scale);
  if (p.fill_fraction == 0.0) p.fill_fraction = shortened && cylinder ? 0.5 : 1.0;
  if (p.static_hold_s == 0.0) p.static_hold_s = shortened ? 0.1 : 0.5;
  if (p.max_settle_s == 0.0) {
    // The cylinder's heap forms while it is lifted; a box keeps flowing after it opens.
    p.max_settle_s = shortened ? (cylinder ? 0.6 : 2.5) : (cylinder ? 2.0 : 3.0);
  }
  if (p.static_hold_s != 0.5) {
    changes->push_back(fmt::format("static after {:g} s below {:g} mm/s (PHYSICS.md: 0.5 s)",
                                   p.static_hold_s, p.static_speed_m_s * 1e3));
  }
}

// The width between a box's side walls: the user's, or the preset's narrowing.
double SimulatedWidth(const LabTestParams& p, double d_max, std::vector<std::string>* changes) {
  const double box_width = p.test == LabTest::kShearBox ? p.shear_box_width_m : p.upper_box_width_m;
  if (p.test == LabTest::kLiftingCylinder) return box_width;
  const double preset_width = ShortenedPreset(p.scale)      ? 6.0 * d_max
                              : p.scale == Scale::kStandard ? 8.0 * d_max
                                                            : box_width;
  const double width =
      p.simulated_width_m > 0.0 ? p.simulated_width_m : std::min(box_width, preset_width);
  if (width < box_width) {
    changes->push_back(fmt::format(
        "box width {:.3f} m -> {:.3f} m between the side walls ({:.1f} largest diameters)",
        box_width, width, width / d_max));
  }
  return width;
}

// Presets (docs/lab-tests.md); each change is listed in `changes`, in this order.
Preset ApplyPreset(const LabTestParams& params, std::vector<std::string>* changes) {
  Preset preset{params};
  LabTestParams& p = preset.p;
  CoarsenFines(p, changes);
  SmokeShortcuts(p, changes);
  FillAndSettleDefaults(p, changes);
  preset.d_max = LargestDiameter(p.ore.groups);
  preset.width = SimulatedWidth(p, preset.d_max, changes);
  if (p.fill_fraction < 1.0) {
    changes->push_back(
        fmt::format("filled to {:g} % of the apparatus height", 100.0 * p.fill_fraction));
  }
  return preset;
}

// ---- Fill: the particles placed loose in the apparatus ------------------------------------

// The apparatus with walls `wall_height` above the floor of its fill region.
Apparatus BuildApparatus(const Preset& preset, double wall_height) {
  switch (preset.p.test) {
    case LabTest::kLiftingCylinder:
      return LiftingCylinder(preset.p, preset.d_max, wall_height);
    case LabTest::kShearBox:
      return ShearBox(preset.p, preset.width, preset.d_max, wall_height);
    case LabTest::kDrawDown:
      return DrawDown(preset.p, preset.width, wall_height);
  }
  return Apparatus{};
}

// The particles of the fill, not yet placed: each one's radius and size group.
struct FillDraw {
  std::vector<double> radii;
  std::vector<uint8_t> group_of;
};

// The mass the apparatus holds at kFillSolidFraction, drawn from the ore.
FillDraw DrawFill(const OreModel& ore, const Apparatus& a) {
  StratifiedFeed feeder(ore.groups, ore.density);
  FillDraw draw;
  const double mass = a.fill_volume * kFillSolidFraction * ore.density;
  for (uint8_t g : feeder.Next(mass)) {
    draw.group_of.push_back(g);
    draw.radii.push_back(ore.groups[g].diameter_mm * 1e-3 / 2.0);
  }
  return draw;
}

// Places the fill at random, layer by layer upwards from the floor of the fill region,
// until every particle has its place: random sequential addition alone jams.
absl::StatusOr<std::vector<ParticleInit>> PlaceInLayers(const FillDraw& draw, const Apparatus& a,
                                                        double placement_height, double d_max,
                                                        uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::vector<ParticleInit> inits;
  std::vector<size_t> unplaced(draw.radii.size());
  std::iota(unplaced.begin(), unplaced.end(), 0);
  double z0 = a.floor_z;
  const double layer = std::max(placement_height / 4.0, 4.0 * d_max);
  std::vector<std::pair<Vec3, double>> below;  // the top of the layer beneath
  while (!unplaced.empty()) {
    std::vector<double> r;
    r.reserve(unplaced.size());
    for (size_t k : unplaced) r.push_back(draw.radii[k]);
    Vec3 lo = a.fill_min, hi = a.fill_max;
    lo.z() = z0;
    hi.z() = z0 + layer;
    Placement placed = PlaceSpheres(r, lo, hi, below, rng, 60, a.inside);
    if (placed.placed.empty()) {
      return absl::InternalError(
          absl::StrFormat("fill: %d particles found no place in a %g m layer of the apparatus",
                          unplaced.size(), layer));
    }
    std::vector<bool> done(unplaced.size(), false);
    below.clear();
    for (size_t k = 0; k < placed.placed.size(); ++k) {
      const size_t idx = unplaced[placed.placed[k]];
      done[placed.placed[k]] = true;
      ParticleInit init;
      init.position = placed.positions[k];
      init.radius = draw.radii[idx];
      init.size_group = draw.group_of[idx];
      init.material = kOre;
      inits.push_back(init);
      if (init.position.z() > hi.z() - d_max) below.push_back({init.position, init.radius});
    }
    std::vector<size_t> rest;
    for (size_t k = 0; k < unplaced.size(); ++k) {
      if (!done[k]) rest.push_back(unplaced[k]);
    }
    unplaced.swap(rest);
    z0 = hi.z();
  }
  return inits;
}

// The loose fill in an apparatus whose walls contain it.
struct Fill {
  Apparatus apparatus;
  std::vector<ParticleInit> particles;
  double placement_height = 0.0;  // m above the floor of the fill region, where it was placed
};

// The fill: the mass the apparatus holds at kFillSolidFraction, placed at random in a
// region tall enough to hold it loose, above the floor of the fill region.
absl::StatusOr<Fill> PlaceFill(const Preset& preset) {
  const double d_max = preset.d_max;
  Fill fill;
  fill.apparatus = BuildApparatus(preset, 1.0);
  const FillDraw draw = DrawFill(preset.p.ore, fill.apparatus);
  Apparatus& a = fill.apparatus;
  fill.placement_height = (a.fill_top_z - a.floor_z) * kFillSolidFraction / kPlacementSolidFraction;
  a = BuildApparatus(preset, fill.placement_height + 2.0 * d_max);
  absl::StatusOr<std::vector<ParticleInit>> placed =
      PlaceInLayers(draw, a, fill.placement_height, d_max, preset.p.seed);
  if (!placed.ok()) return placed.status();
  fill.particles = std::move(*placed);
  // The walls must contain the placed fill.
  double placed_top = a.floor_z;
  for (const ParticleInit& init : fill.particles)
    placed_top = std::max(placed_top, init.position.z() + init.radius);
  if (placed_top - a.floor_z + d_max > fill.placement_height + 2.0 * d_max) {
    a = BuildApparatus(preset, placed_top - a.floor_z + d_max);
  }
  return fill;
}

SimulationConfig ConfigFor(const LabTestParams& p, const BoundModel& bound, const Apparatus& a) {
  SimulationConfig config = ConfigFromModel(bound, p.threads, p.max_particles);
  config.walls = a.walls;
  config.domain = a.domain;
  config.track_contact_forces = !p.vtk_directory.empty();  // for the frames only
  return config;
}

// ---- The run the stages share ---------------------------------------------------------------

// The running simulation of a lab test and what every stage does between its checks:
// advance, write the VTK frames, move the progress bar, judge whether the particles are
// still.
class LabRun {
 public:
  // `ore` is the user's, before the preset: the frames show its sizes beside the simulated
  // ones. `estimate` is the simulated time the whole test is expected to take, s.
  LabRun(Simulation& sim, const Apparatus& a, const LabTestParams& p, const OreModel& ore,
         double estimate, const std::function<void(double)>& progress)
      : sim_(sim),
        apparatus_(a),
        check_every_(
            std::max(1, static_cast<int>(std::lround(kCheckInterval / sim.time_step().time_step)))),
        vtk_(p.vtk_directory, p.vtk_interval_s, p.vtk_format),
        estimate_(estimate),
        progress_(progress),
        stop_(p.stop) {
    for (const SizeGroup& g : ore.groups) frame_extras_.ore_diameter_mm.push_back(g.diameter_mm);
  }

  Simulation& sim() { return sim_; }

  // A VTK frame, if one is due (or `force`).
  absl::Status Frame(bool force) { return vtk_.Maybe(sim_, force, frame_extras_); }

  // Runs to the next check (kCheckInterval), writing frames and reporting progress.
  absl::Status Advance() {
    if (absl::Status s = sim_.Run(check_every_); !s.ok()) return s;
    if (absl::Status s = Frame(false); !s.ok()) return s;
    if (progress_) progress_(std::min(0.99, sim_.time() / estimate_));
    if (stop_.stop_requested()) {
      return absl::CancelledError(
          absl::StrFormat("lab test: stopped at t=%g s (asked to stop)", sim_.time()));
    }
    return absl::OkStatus();
  }

  // Runs until `stillness()` has stayed below `speed` for `hold` seconds, or for `limit`
  // seconds; returns whether it got there.
  absl::StatusOr<bool> Settle(const std::function<double()>& stillness, double speed, double hold,
                              double limit) {
    const double start = sim_.time();
    double quiet_since = -1.0;
    while (sim_.time() - start < limit) {
      if (absl::Status s = Advance(); !s.ok()) return s;
      if (stillness() < speed) {
        if (quiet_since < 0.0) quiet_since = sim_.time();
        if (sim_.time() - quiet_since >= hold) return true;
      } else {
        quiet_since = -1.0;
      }
    }
    return false;
  }

  // Speed that `quantile` of the particles in the apparatus do not exceed (1 = the fastest).
  double SpeedQuantile(double quantile) {
    const ParticleStore& ps = sim_.particles();
    speeds_.clear();
    for (size_t k = 0; k < ps.size(); ++k) {
      if (apparatus_.in_apparatus(ps.position[k])) speeds_.push_back(ps.velocity[k].squaredNorm());
    }
    if (speeds_.empty()) return 0.0;
    const size_t rank = std::min(speeds_.size() - 1,
                                 static_cast<size_t>(std::floor(quantile * (speeds_.size() - 1))));
    std::nth_element(speeds_.begin(), speeds_.begin() + rank, speeds_.end());
    return std::sqrt(speeds_[rank]);
  }

  // Static (docs/lab-tests.md): 99 % of the particles below the static speed. A few
  // particles of a frictional, cohesive bed keep oscillating in their contact springs
  // (the tangential and rolling springs have no dashpot, as in the paper's Rocky) at a
  // millimetre per second while the surface no longer changes.
  double StaticSpeed() { return SpeedQuantile(0.99); }

  // Mass-weighted rms speed of all particles.
  double RmsSpeed() const {
    const ParticleStore& ps = sim_.particles();
    double e = 0.0, m = 0.0;
    for (size_t k = 0; k < ps.size(); ++k) {
      e += ps.mass[k] * ps.velocity[k].squaredNorm();
      m += ps.mass[k];
    }
    return m > 0.0 ? std::sqrt(e / m) : 0.0;
  }

  absl::StatusOr<std::vector<std::string>> Finish() { return vtk_.Finish(); }

 private:
  Simulation& sim_;
  const Apparatus& apparatus_;
  const int check_every_;  // steps between checks
  VtkSeries vtk_;
  ParticleFrameExtras frame_extras_;
  const double estimate_;
  const std::function<void(double)>& progress_;
  const std::stop_token stop_;
  std::vector<double> speeds_;  // scratch of SpeedQuantile
};

// ---- Settle the fill, act, settle until static ----------------------------------------------

// Lets the fill settle, then strikes off what stands above the apparatus's fill height,
// as a lab operator levels a full cylinder or box.
absl::Status SettleAndStrikeOff(LabRun& run, const Apparatus& a, double d_max) {
  if (absl::Status s = run.Frame(true); !s.ok()) return s;
  // The fill is settled when it has stopped compacting (its mass-weighted rms speed is
  // below 5 mm/s); a few rattlers may still move.
  absl::StatusOr<bool> filled = run.Settle([&] { return run.RmsSpeed(); }, 5e-3, 0.02, 2.0);
  if (!filled.ok()) return filled.status();
  Simulation& sim = run.sim();
  std::vector<uint32_t> above;
  const ParticleStore& ps = sim.particles();
  double top = a.floor_z;
  for (size_t k = 0; k < ps.size(); ++k) {
    top = std::max(top, ps.position[k].z() + ps.radius[k]);
    if (ps.position[k].z() > a.fill_top_z) above.push_back(ps.id[k]);
  }
  if (top < a.fill_top_z - d_max) {
    return absl::InternalError(absl::StrFormat(
        "the settled fill reaches %g m, short of the fill height %g m", top, a.fill_top_z));
  }
  sim.RemoveParticles(above);
  if (absl::Status s = sim.Run(64); !s.ok()) return s;  // the removal takes effect
  sim.ClearRemoved();
  return absl::OkStatus();
}

// The settled, levelled fill: its mass, count and bulk density.
void WeighFill(const ParticleStore& ps, const Apparatus& a, LabTestResult* result) {
  for (size_t k = 0; k < ps.size(); ++k) result->fill_mass_kg += ps.mass[k];
  result->fill_count = static_cast<int64_t>(ps.size());
  result->bulk_density_kg_m3 = result->fill_mass_kg / a.fill_volume;
}

// Lifts the cylinder, opens the flap or drops the trapdoor, and runs until it is clear.
absl::Status Act(LabRun& run, const Apparatus& a) {
  Simulation& sim = run.sim();
  Motion action = a.action;
  action.start_time = sim.time();
  if (absl::Status s = sim.SetWallMotion(a.moving_wall, action); !s.ok()) return s;
  const double action_end = sim.time() + a.action_duration;
  while (sim.time() < action_end) {
    if (absl::Status s = run.Advance(); !s.ok()) return s;
  }
  return absl::OkStatus();
}

// Settles until static, or for max_settle; notes how long and how still, and writes the
// last frame.
absl::Status SettleUntilStatic(LabRun& run, const LabTestParams& p, LabTestResult* result) {
  const double settle_start = run.sim().time();
  absl::StatusOr<bool> settled = run.Settle([&] { return run.StaticSpeed(); }, p.static_speed_m_s,
                                            p.static_hold_s, p.max_settle_s);
  if (!settled.ok()) return settled.status();
  result->static_reached = *settled;
  result->settle_time_s = run.sim().time() - settle_start;
  result->max_speed_m_s = run.SpeedQuantile(1.0);
  result->p99_speed_m_s = run.StaticSpeed();
  return run.Frame(true);
}

// ---- Measure ----------------------------------------------------------------------------------

// What left its place (out of the cylinder's footprint, out of the shear box, through
// the draw-down opening, or out of the domain), and whether that makes a flow.
void MeasureFlow(const ParticleStore& ps, const Apparatus& a, const LabTestParams& p,
                 LabTestResult* result) {
  double kept = 0.0, moved = 0.0;
  for (size_t k = 0; k < ps.size(); ++k) {
    const Vec3& x = ps.position[k];
    kept += ps.mass[k];
    switch (p.test) {
      case LabTest::kLiftingCylinder:
        if (std::hypot(x.x(), x.y()) > p.cylinder_diameter_m / 2.0) moved += ps.mass[k];
        break;
      case LabTest::kShearBox:
        if (x.x() > p.shear_box_length_m) moved += ps.mass[k];
        break;
      case LabTest::kDrawDown:
        if (x.z() < a.floor_z) moved += ps.mass[k];
        break;
    }
  }
  moved += result->fill_mass_kg - kept;  // removed: left the apparatus
  result->moved_mass_kg = moved;
  result->flowed = moved >= kFlowedFraction * result->fill_mass_kg;
}

// Surface particles faster than this are still flying or rolling down, not part of it.
double MovingSpeed(const LabTestParams& p) { return 50.0 * p.static_speed_m_s; }  // 5 cm/s

// The heap on the base plate; particles still hanging in the lifted cylinder are not part
// of it.
absl::StatusOr<AngleReport> CylinderHeap(const Simulation& sim, const LabTestParams& p,
                                         const Apparatus& a) {
  const double rim = sim.walls()[a.moving_wall].motion.Progress(sim.time());
  HeapOptions o;
  o.axis_point = Vec3::Zero();
  o.floor_z = 0.0;
  absl::StatusOr<AngleMeasurement> heap = MeasureHeapAngle(
      Surface(
          sim.particles(), [&](const Vec3& x) { return x.z() < rim; }, MovingSpeed(p)),
      o);
  if (!heap.ok()) return heap.status();
  return AngleReport{LabTestAngleNames(p.test)[0], "heap on the base plate", *heap};
}

absl::StatusOr<AngleReport> ShearBoxSlope(const Simulation& sim, const Preset& preset) {
  const LabTestParams& p = preset.p;
  const std::vector<SurfaceParticle> surface = Surface(
      sim.particles(), [&](const Vec3& x) { return x.x() < p.shear_box_length_m; }, MovingSpeed(p));
  absl::StatusOr<AngleMeasurement> slope = Slope(surface, Vec3::UnitX(), 0.0, p.shear_box_length_m,
                                                 preset.width / 2.0, 0.0, preset.d_max);
  if (!slope.ok()) return slope.status();
  return AngleReport{LabTestAngleNames(p.test)[0], "slope left in the box", *slope};
}

// The two slopes left in the upper box, pooled, and the heap in the lower box.
absl::StatusOr<std::vector<AngleReport>> DrawDownSlopes(const Simulation& sim, const Preset& preset,
                                                        const Apparatus& a) {
  const LabTestParams& p = preset.p;
  const double d_max = preset.d_max, hw = preset.width / 2.0;
  const double zu = a.floor_z, l = p.upper_box_length_m;
  const double slot = p.opening_fraction * l / 2.0;
  const std::vector<SurfaceParticle> upper = Surface(
      sim.particles(), [&](const Vec3& x) { return x.z() > zu; }, MovingSpeed(p));
  const std::vector<SurfaceParticle> lower = Surface(
      sim.particles(), [&](const Vec3& x) { return x.z() < zu; }, MovingSpeed(p));
  std::vector<AngleMeasurement> upper_parts, lower_parts;
  for (double side : {-1.0, 1.0}) {
    // Each slope descends towards the opening; along coordinates grow towards it.
    const Vec3 downhill = -side * Vec3::UnitX();
    // The upper box is shallow (6.7 largest diameters at the paper's sizes): its slopes
    // span about 3 diameters along the box, so they are binned by half a diameter.
    absl::StatusOr<AngleMeasurement> u =
        Slope(upper, downhill, -l / 2.0, -slot, hw, zu, d_max, d_max / 2.0);
    if (!u.ok()) return u.status();
    upper_parts.push_back(*u);
    if (lower.empty()) continue;
    // The heap under the opening descends away from it.
    absl::StatusOr<AngleMeasurement> b =
        Slope(lower, side * Vec3::UnitX(), 0.0, p.lower_box_length_m / 2.0, a.lower_half_width, 0.0,
              d_max);
    if (b.ok()) lower_parts.push_back(*b);
  }
  AngleMeasurement heap = Pool(lower_parts);
  if (lower_parts.empty()) heap.note = "nothing reached the lower box";
  return std::vector<AngleReport>{
      {LabTestAngleNames(p.test)[0], "slopes left in the upper box", Pool(upper_parts)},
      {LabTestAngleNames(p.test)[1], "heap in the lower box", heap}};
}

// The angles of the settled apparatus, in the order LabTestAngleNames lists them.
absl::StatusOr<std::vector<AngleReport>> MeasureAngles(const Simulation& sim, const Preset& preset,
                                                       const Apparatus& a) {
  absl::StatusOr<AngleReport> one;
  switch (preset.p.test) {
    case LabTest::kLiftingCylinder:
      one = CylinderHeap(sim, preset.p, a);
      break;
    case LabTest::kShearBox:
      one = ShearBoxSlope(sim, preset);
      break;
    case LabTest::kDrawDown:
      return DrawDownSlopes(sim, preset, a);
  }
  if (!one.ok()) return one.status();
  return std::vector<AngleReport>{*std::move(one)};
}

}  // namespace

// Preset, fill, settle and strike off, act, settle until static, measure: each stage is
// one function above, shared by the three tests; the apparatus is what differs.
absl::StatusOr<LabTestResult> RunLabTest(const LabTestParams& params,
                                         const std::function<void(double)>& progress) {
  if (absl::Status s = ValidateLabTest(params); !s.ok()) return s;
  const auto wall_start = std::chrono::steady_clock::now();
  LabTestResult result;
  result.test = params.test;
  const Preset preset = ApplyPreset(params, &result.preset_changes);
  const LabTestParams& p = preset.p;
  absl::StatusOr<BoundModel> bound = BindOreModel(p.ore);
  if (!bound.ok()) return bound.status();
  result.model_spec = bound->model.ToString();

  absl::StatusOr<Fill> fill = PlaceFill(preset);
  if (!fill.ok()) return fill.status();
  const Apparatus& a = fill->apparatus;
  absl::StatusOr<std::unique_ptr<Simulation>> created =
      Simulation::Create(ConfigFor(p, *bound, a), fill->particles);
  if (!created.ok()) return created.status();
  Simulation& sim = **created;
  result.time_step_s = sim.time_step().time_step;
  // Simulated time for the progress bar: fill, action and the longest final settle. A bar
  // that jumps to the end when the bed is static early beats one held at 99 % through a
  // settle longer than guessed (a standard shear box's last settle took over 15 minutes).
  const double fill_estimate = std::sqrt(2.0 * fill->placement_height / 9.81) + 0.3;
  LabRun run(sim, a, p, params.ore, fill_estimate + a.action_duration + p.max_settle_s, progress);

  if (absl::Status s = SettleAndStrikeOff(run, a, preset.d_max); !s.ok()) return s;
  WeighFill(sim.particles(), a, &result);
  spdlog::info(
      "{}: fill {:.3f} kg in {} particles, bulk density {:.0f} kg/m^3, settled at {:.3f} s",
      LabTestName(p.test), result.fill_mass_kg, result.fill_count, result.bulk_density_kg_m3,
      sim.time());
  if (absl::Status s = Act(run, a); !s.ok()) return s;
  if (absl::Status s = SettleUntilStatic(run, p, &result); !s.ok()) return s;
  MeasureFlow(sim.particles(), a, p, &result);
  absl::StatusOr<std::vector<AngleReport>> angles = MeasureAngles(sim, preset, a);
  if (!angles.ok()) return angles.status();
  result.angles = std::move(*angles);

  result.particles = static_cast<int64_t>(sim.particles().size());
  result.steps = sim.step_count();
  result.simulated_time_s = sim.time();
  result.wall_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  absl::StatusOr<std::vector<std::string>> files = run.Finish();
  if (!files.ok()) return files.status();
  result.files_written = std::move(*files);
  if (progress) progress(1.0);
  return result;
}

}  // namespace dem::scenario
