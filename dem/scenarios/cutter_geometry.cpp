#include "dem/scenarios/cutter_geometry.h"

#include <algorithm>
#include <cmath>

#include "absl/strings/str_format.h"

namespace dem::scenario {
namespace {
constexpr double kDeg = M_PI / 180.0;
}  // namespace

absl::StatusOr<CutterPlant> LayOutPlant(const CutterParams& p, double width, double feed_kg_s,
                                        double d_max) {
  CutterPlant plant;
  plant.width = width;
  plant.half_width = width / 2.0;
  plant.belt_z = p.drop_height_m;
  plant.batch_dt = std::max(0.01, 2.5 * d_max / p.belt_speed_m_s);
  plant.batch_length = p.belt_speed_m_s * plant.batch_dt;
  plant.belt_length = plant.batch_length + 0.06;
  // A loose bed (30 % solids), never shallower than two largest diameters.
  const double batch_solid = feed_kg_s * plant.batch_dt / p.ore.density;
  plant.batch_height = std::max(2.0 * d_max, batch_solid / (0.3 * plant.batch_length * width));
  const double flap_angle = p.flap_angle_deg * kDeg;
  plant.flap_top = Vec3(p.flap_distance_m, 0, plant.belt_z + plant.batch_height + 0.03);
  plant.flap_u = p.flap_length_m * Vec3(std::cos(flap_angle), 0, -std::sin(flap_angle));
  plant.flap_bottom = plant.flap_top + plant.flap_u;
  if (plant.flap_bottom.z() < 0.05) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "the flap ends %g m above the lip plane with this feed's bed height %g m; raise "
        "drop_height_m=%g",
        plant.flap_bottom.z(), plant.batch_height, p.drop_height_m));
  }
  return plant;
}

absl::StatusOr<CutterShape> ShapeCutter(const CutterParams& p, double half_width, double d_max) {
  CutterShape shape;
  shape.half_aperture = p.aperture_mm * 1e-3 / 2.0;
  shape.half_length = half_width + p.cutter_margin_m;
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
  return shape;
}

bool InCutterBody(const CutterShape& c, const Vec3& x, double r, double cutter_x) {
  if (std::abs(x.x() - cutter_x) >= c.half_aperture || std::abs(x.y()) >= c.half_length)
    return false;
  const double bottom =
      -c.depth + (c.half_length - x.y()) * (c.low_z + c.depth) / (2.0 * c.half_length);
  return x.z() < 0.0 && x.z() > bottom - r;
}

bool InCutterReceptacle(const CutterShape& c, const Vec3& x, double r, double cutter_x) {
  return x.y() <= -c.half_length && x.z() < c.low_z + c.outlet_height &&
         std::abs(x.x() - cutter_x) < c.half_aperture + 0.02 + r;
}

bool FellPastTheLips(const CutterShape& c, const Vec3& x, double margin, double cutter_x) {
  const bool below_lips = x.z() < -c.lip_dz - margin;
  const bool beside =
      std::abs(x.x() - cutter_x) > c.reach() + margin || std::abs(x.y()) > c.half_length + margin;
  return below_lips || beside;
}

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

CutterScene BuildCutterScene(const CutterPlant& plant, const CutterShape& shape,
                             double belt_speed_m_s, double x_park) {
  const double half_w = plant.half_width, width = plant.width, belt_length = plant.belt_length;
  CutterScene scene;
  Wall belt = MakeRectangle("belt", {-belt_length, -half_w, plant.belt_z}, {belt_length, 0, 0},
                            {0, width, 0}, kBelt);
  belt.surface_velocity = Vec3(belt_speed_m_s, 0, 0);
  scene.walls.push_back(belt);
  // The skirts keep the stream's edges from spilling off the belt and the flap.
  const double skirt_bottom = plant.flap_bottom.z() - 0.02;
  const double skirt_top = plant.flap_top.z() + 0.05;
  const double skirt_end = plant.flap_bottom.x() + 0.05;
  for (double side : {-half_w, half_w}) {
    scene.walls.push_back(
        MakeRectangle(side < 0 ? "skirt_left" : "skirt_right", {-belt_length, side, skirt_bottom},
                      {skirt_end + belt_length, 0, 0}, {0, 0, skirt_top - skirt_bottom}, kSteel));
  }
  scene.walls.push_back(MakeRectangle("flap", plant.flap_top - Vec3(0, half_w, 0), plant.flap_u,
                                      {0, width, 0}, kSteel));
  scene.cutter_wall = scene.walls.size();
  scene.walls.push_back(BuildCutter(shape, x_park));
  const double floor_z = shape.low_z - shape.receptacle_depth - 0.05;
  scene.domain = std::pair{Vec3(-belt_length - 0.2, -half_w - 0.5, floor_z),
                           Vec3(x_park + 5.0, half_w + 0.5, skirt_top + 0.5)};
  return scene;
}

}  // namespace dem::scenario
