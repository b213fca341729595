#pragma once
// The cutter scenario's walls (docs/cutter.md, "Geometry"): the belt's last stretch, its
// skirts and the flap that turn the feed into a falling stream, and the cutter body with
// its receptacle. Belt head at x = 0, lip plane z = 0, stream across y.
#include <utility>
#include <vector>

#include "absl/status/statusor.h"
#include "dem/scenarios/cutter.h"
#include "dem/walls.h"

namespace dem::scenario {

// The belt, the bed the feed is placed in and the flap, sized to the simulated stream.
struct CutterPlant {
  double width = 0.0, half_width = 0.0;  // of the simulated stream
  double belt_z = 0.0;                   // belt surface above the lip plane
  // Every batch_dt a batch is placed in a bed batch_length long and batch_height deep.
  double batch_dt = 0.0, batch_length = 0.0, batch_height = 0.0;
  double belt_length = 0.0;            // the belt's last stretch: the feed lands on it
  Vec3 flap_top, flap_u, flap_bottom;  // flap_u runs down the plate, top edge to bottom
};
// `p` as simulated (diameters scaled); fails when the flap, raised above this feed's bed,
// ends too close to the lip plane.
absl::StatusOr<CutterPlant> LayOutPlant(const CutterParams& p, double width, double feed_kg_s,
                                        double d_max);

// The cutter body in its own frame: aperture centred on x = 0, lip plane z = 0, slot
// along y; the bottom falls towards -y at the cutter angle into the receptacle.
struct CutterShape {
  double half_aperture, half_length, depth, low_z, outlet_height, lip_dx, lip_dz;
  double receptacle_length, receptacle_depth;
  double reach() const { return half_aperture + lip_dx; }  // centre to a lip's outer edge
};
// `p` as simulated (aperture scaled); fails on an outlet as deep as the low end.
absl::StatusOr<CutterShape> ShapeCutter(const CutterParams& p, double half_width, double d_max);

// Whether a sphere at `x` of radius `r` is inside the slot, above the bottom, with the
// cutter centred on `cutter_x`.
bool InCutterBody(const CutterShape& c, const Vec3& x, double r, double cutter_x);

// Whether a sphere at `x` of radius `r` has reached the receptacle: past the slot's low
// end, below the outlet's top and between the receptacle's sides.
bool InCutterReceptacle(const CutterShape& c, const Vec3& x, double r, double cutter_x);
// Whether a point at `x`, known to be outside the body, has fallen more than `margin` below
// the lips or is more than `margin` beside them: past the cutter for good.
bool FellPastTheLips(const CutterShape& c, const Vec3& x, double margin, double cutter_x);

// The cutter and its receptacle, one mesh of named pieces, centred on `x_park`.
Wall BuildCutter(const CutterShape& c, double x_park);

struct CutterScene {
  std::vector<Wall> walls;  // belt, skirts, flap, cutter
  size_t cutter_wall = 0;
  std::pair<Vec3, Vec3> domain;
};
CutterScene BuildCutterScene(const CutterPlant& plant, const CutterShape& shape,
                             double belt_speed_m_s, double x_park);

}  // namespace dem::scenario
