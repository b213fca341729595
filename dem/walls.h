#pragma once
// Rigid walls: infinite planes and triangle meshes, each with a prescribed motion
// and an optional surface (conveyor) velocity.
#include <array>
#include <limits>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "dem/vec.h"

namespace dem {

struct Motion {
  enum class Kind { kNone, kTranslation, kRotation };
  Kind kind = Kind::kNone;
  double start_time = 0.0;  // s
  // Translation: accelerate at `acceleration` to `speed`, cruise, decelerate at
  // `deceleration` to rest after `distance`. Zero acceleration means an instant start;
  // an infinite distance never stops.
  Vec3 direction = Vec3::UnitX();
  double speed = 0.0;         // m/s
  double acceleration = 0.0;  // m/s^2 (0: instant)
  double deceleration = 0.0;  // m/s^2 (0: instant stop)
  double distance = std::numeric_limits<double>::infinity();  // m
  // A shuttle: `passes` legs of `distance`, alternately forth along `direction` and back,
  // each starting `dwell` seconds after the last stopped (a reversing sampler's strokes).
  int passes = 1;
  double dwell = 0.0;  // s
  // Rotation about an axis at constant angular speed, up to `angle`.
  Vec3 axis_point = Vec3::Zero();
  Vec3 axis_direction = Vec3::UnitZ();
  double angular_speed = 0.0;  // rad/s
  double angle = std::numeric_limits<double>::infinity();  // rad

  // Displacement along `direction` (translation) or angle (rotation) and its rate at
  // time t; a shuttle's return legs have a negative rate.
  double Progress(double t) const;
  double Rate(double t) const;
  // Duration of one translation leg, from rest to rest (infinite for an endless one).
  double LegDuration() const;
};

struct Wall {
  enum class Kind { kPlane, kMesh };
  std::string name;
  Kind kind = Kind::kMesh;
  int material = 0;
  Motion motion;
  Vec3 surface_velocity = Vec3::Zero();  // conveyor: tangential velocity of the surface, m/s
  // From this time on the wall is gone (a gate opened, a trapdoor dropped): no contacts, no
  // drawing. Removing beats moving a wall away fast, whose dashpot drags touching spheres.
  double remove_at = std::numeric_limits<double>::infinity();  // s
  bool RemovedAt(double t) const { return t >= remove_at; }

  // Plane (static, one-sided): the sphere lives on the side the normal points to.
  Vec3 plane_point = Vec3::Zero();
  Vec3 plane_normal = Vec3::UnitZ();

  // Mesh (two-sided triangles).
  std::vector<Vec3> reference_vertices;
  std::vector<Vec3> vertices;
  std::vector<std::array<uint32_t, 3>> triangles;
  // Named pieces of a mesh built with AppendMesh (a cutter's lips, bottom, receptacle), for
  // output: their names, and each triangle's index into them. Empty: one piece, the wall.
  std::vector<std::string> part_names;
  std::vector<uint16_t> triangle_part;

  // Rigid-body velocity at the current time.
  Vec3 linear_velocity = Vec3::Zero();
  Vec3 angular_velocity = Vec3::Zero();
  Vec3 rotation_centre = Vec3::Zero();

  // Moves the vertices to their place at time t and sets the rigid-body velocity.
  void MoveTo(double t);
  Vec3 PointVelocity(const Vec3& p) const {
    return linear_velocity + Cross(angular_velocity, p - rotation_centre) + surface_velocity;
  }
};

// Meshes built in code.
Wall MakePlane(std::string name, const Vec3& point, const Vec3& normal, int material);
// Rectangle with corner `origin`, sides `u` and `v`, split into 2 n_u n_v triangles.
Wall MakeRectangle(std::string name, const Vec3& origin, const Vec3& u, const Vec3& v, int material,
                   int n_u = 1, int n_v = 1);
// Axis-aligned box of triangles; `open_top` leaves out the z = max face.
Wall MakeBox(std::string name, const Vec3& min, const Vec3& max, int material, bool open_top);
// Open cylinder (tube) about the z axis through `base_centre`, with `segments` facets.
Wall MakeCylinder(std::string name, const Vec3& base_centre, double radius, double height,
                  int segments, int material);
// Adds the triangles of mesh `part` to mesh `into` (one rigid body built from pieces). A
// named `part` is recorded as a piece of `into` (part_names); an unnamed one belongs to
// `into` itself.
void AppendMesh(Wall& into, const Wall& part);
// ASCII or binary STL, scaled by `scale` (e.g. 0.001 for millimetres); vertices welded.
absl::StatusOr<Wall> LoadStl(const std::string& path, std::string name, int material,
                             double scale);

enum class Feature : uint8_t { kFace, kEdge, kVertex };
struct ClosestPoint {
  Vec3 point;
  Feature feature;
};
// Closest point of triangle abc to p (Ericson, Real-Time Collision Detection, 5.1.5).
ClosestPoint ClosestPointOnTriangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c);

}  // namespace dem
