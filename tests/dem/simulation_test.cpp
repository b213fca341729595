#include "dem/simulation.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>

#include "absl/strings/str_format.h"

namespace dem {
namespace {

SimulationConfig Config(const std::string& model, std::vector<Wall> walls = {}) {
  SimulationConfig config;
  config.materials = {{"grain", 2830.0, 1e7, 0.3}};
  config.model = *ParseModelSpec(model);
  config.walls = std::move(walls);
  config.threads = 1;
  return config;
}

ParticleInit Sphere(const Vec3& x, double r) {
  ParticleInit p;
  p.position = x;
  p.radius = r;
  return p;
}

constexpr const char* kModel =
    "normal=hysteretic_linear(restitution=0.3) tangential=coulomb_spring(mu_s=0.5) body=gravity";

TEST(TimeStep, IsComputedFromTheStiffestLightestPair) {
  auto sim = Simulation::Create(Config(kModel),
                                {Sphere(Vec3::Zero(), 1.25e-3), Sphere(Vec3(0.01, 0, 0), 7.5e-3)});
  ASSERT_TRUE(sim.ok()) << sim.status();
  const TimeStepReport& ts = (*sim)->time_step();
  // 2.5 mm pair: Knl = E d / 2, m* = m / 2: unloading stage e (pi/2) sqrt(m*/Knl).
  const double m = SphereMass(1.25e-3, 2830.0);
  const double expected = 0.3 * 0.5 * kPi * std::sqrt((m / 2) / (1e7 * 2.5e-3 / 2));
  EXPECT_NEAR(ts.resolved_time, expected, 1e-12);
  EXPECT_NEAR(ts.time_step, expected / kDefaultStepsPerResolvedTime, 1e-13);
  EXPECT_NEAR(ts.stable_time_step, expected / kMinStepsPerResolvedTime, 1e-13);
  EXPECT_EQ(ts.critical_radius, 1.25e-3);
  EXPECT_GT(ts.contact_duration, ts.resolved_time);
}

TEST(TimeStep, FixedStepAboveTheStableOneIsRefusedUnlessForced) {
  SimulationConfig config = Config(kModel);
  config.time_step = 1e-5;
  auto refused = Simulation::Create(config, {Sphere(Vec3::Zero(), 1.25e-3)});
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(std::string(refused.status().message()).find("time_step=1e-05 s is above the stable"),
            std::string::npos)
      << refused.status();
  config.force_time_step = true;
  auto forced = Simulation::Create(config, {Sphere(Vec3::Zero(), 1.25e-3)});
  ASSERT_TRUE(forced.ok());
  EXPECT_TRUE((*forced)->time_step().forced);
  EXPECT_EQ((*forced)->time_step().time_step, 1e-5);
}

// A sphere resting over a face, an edge and a vertex of a finely meshed floor (triangles
// smaller than the sphere) feels exactly one contact, and the floor carries its weight.
TEST(MeshWalls, SphereOnAFinelyMeshedFloorFeelsOneContactWhereverItRests) {
  const double r = 5e-3;
  const double cell = 2e-3;  // triangle legs shorter than the sphere's radius
  for (const Vec3& spot : {Vec3(0.0003, 0.0007, 0), Vec3(0.001, 0.0, 0), Vec3(0.0, 0.0, 0)}) {
    std::vector<Wall> walls = {MakeRectangle("floor", Vec3(-0.02, -0.02, 0), Vec3(0.04, 0, 0),
                                             Vec3(0, 0.04, 0), 0, 20, 20)};
    ASSERT_NEAR(0.04 / 20, cell, 1e-12);
    const double settled = SphereMass(r, 2830.0) * 9.81 / (1e7 * r);
    auto sim =
        Simulation::Create(Config(kModel, walls), {Sphere(spot + Vec3(0, 0, r - settled), r)});
    ASSERT_TRUE(sim.ok()) << sim.status();
    ASSERT_TRUE((*sim)->Run(20000).ok());
    EXPECT_EQ((*sim)->contacts().particle_wall, 1) << "at " << spot.transpose();
    EXPECT_NEAR((*sim)->particles().position[0].z(), r - settled, 1e-7)
        << "at " << spot.transpose();
    EXPECT_LT((*sim)->particles().velocity[0].norm(), 1e-4);
  }
}

// In a concave corner both faces push: a sphere pressed into the corner of a box by
// tilted gravity rests with two contacts.
TEST(MeshWalls, SphereInAConcaveCornerTouchesBothFaces) {
  const double r = 5e-3;
  std::vector<Wall> walls = {MakeBox("box", Vec3::Zero(), Vec3(0.05, 0.05, 0.05), 0, true)};
  SimulationConfig config = Config(
      "normal=hysteretic_linear(restitution=0.3) tangential=coulomb_spring(mu_s=0.5) "
      "body=gravity(gx=-5,gz=-9.81)",
      walls);
  auto sim = Simulation::Create(config, {Sphere(Vec3(r, 0.025, r), r)});
  ASSERT_TRUE(sim.ok()) << sim.status();
  ASSERT_TRUE((*sim)->Run(40000).ok());
  EXPECT_EQ((*sim)->contacts().particle_wall, 2);
  EXPECT_LT((*sim)->particles().velocity[0].norm(), 1e-3);
}

// A sphere on a meshed incline under vertical gravity: the floor's plane goes down along
// `down` (unit) and has the upward normal `up`; the sphere starts with its centre above
// `spot` at its static overlap, so that no bounce unloads the contact.
struct InclineRun {
  double travelled;          // m along `down`, from 0.05 s to the end
  double acceleration;       // m/s^2 along `down`, mean from 0.05 s to the end
  std::vector<double> force;  // net force along `down` at each step after 0.05 s, N
};
InclineRun RunOnIncline(const Wall& floor, const Vec3& spot, const Vec3& down, const Vec3& up,
                        double mu, bool locked, double duration) {
  const double r = 5e-3, g = 9.81;
  const std::string model = absl::StrFormat(
      "normal=hysteretic_linear(restitution=0.3) tangential=coulomb_spring(mu_s=%.17g) "
      "body=gravity",
      mu);
  const double settled = SphereMass(r, 2830.0) * g * up.z() / (1e7 * r);  // m g cos b / Knl
  ParticleInit p = Sphere(spot + up * (r - settled), r);
  p.rotation_locked = locked;
  auto created = Simulation::Create(Config(model, {floor}), {p});
  EXPECT_TRUE(created.ok()) << created.status();
  Simulation& sim = **created;
  const double dt = sim.time_step().time_step;
  EXPECT_TRUE(sim.Run(static_cast<int64_t>(std::llround(0.05 / dt))).ok());
  const double x1 = sim.particles().position[0].dot(down);
  const double v1 = sim.particles().velocity[0].dot(down);
  const double t1 = sim.time();
  InclineRun out{0.0, 0.0, {}};
  const int64_t steps = static_cast<int64_t>(std::llround((duration - 0.05) / dt));
  for (int64_t k = 0; k < steps; ++k) {
    EXPECT_TRUE(sim.Run(1).ok());
    out.force.push_back(sim.particles().force[0].dot(down));
  }
  out.travelled = sim.particles().position[0].dot(down) - x1;
  out.acceleration = (sim.particles().velocity[0].dot(down) - v1) / (sim.time() - t1);
  return out;
}

// A rotation-locked sphere resting exactly over the shared diagonal edge of two triangles,
// or over a vertex shared by six, sticks 2 degrees below the friction angle atan(mu) and
// slides 2 degrees above it at a = g (sin b - mu cos b), as on a face or a plane. Round-off
// hands the contact from one triangle to the next; the tangential spring must go along.
TEST(MeshWalls, SphereOnASharedEdgeOrVertexSticksBelowTheFrictionAngleAndSlidesAbove) {
  const double mu = 0.37, g = 9.81, degree = kPi / 180.0, side = 0.1;
  const Vec3 across = Vec3::UnitY();
  for (const double b : {std::atan(mu) - 2 * degree, std::atan(mu) + 2 * degree}) {
    const Vec3 down(std::cos(b), 0, -std::sin(b));
    const Vec3 up = down.cross(across);
    // Edge: one cell turned 45 degrees, its diagonal running straight down the slope, the
    // sphere at three places along it (where round-off made it creep by 0.5 to 1 mm in 0.3 s).
    const Vec3 u = (down - across) * (side / std::sqrt(2.0));
    const Vec3 v = (down + across) * (side / std::sqrt(2.0));
    const Vec3 cell_origin = Vec3(0.1, 0.2, 0.1) - (u + v) / 2;
    const Wall cell = MakeRectangle("cell", cell_origin, u, v, 0);
    std::vector<std::pair<Wall, Vec3>> spots;
    for (double t : {0.3, 0.5, 0.7}) spots.push_back({cell, cell_origin + (u + v) * t});
    // Vertex: the centre of a 2 x 2 rectangle, down the slope along an edge from it
    // (crept 3.9 mm in 0.3 s).
    const Wall grid = MakeRectangle("grid", Vec3(0.013, -0.021, 0.3) - (down + across) * (side / 2),
                                    down * side, across * side, 0, 2, 2);
    Vec3 centre = grid.vertices[0];  // the mesh's own vertex, not a recomputed point
    for (const Vec3& x : grid.vertices) {
      if ((x - Vec3(0.013, -0.021, 0.3)).norm() < (centre - Vec3(0.013, -0.021, 0.3)).norm()) centre = x;
    }
    spots.push_back({grid, centre});
    for (const auto& [floor, spot] : spots) {
      const InclineRun run = RunOnIncline(floor, spot, down, up, mu, true, 0.3);
      if (b < std::atan(mu)) {
        // Sticking: once loaded, the spring holds a constant load without creep.
        EXPECT_LT(std::abs(run.travelled), 1e-7) << "at " << spot.transpose();
      } else {
        const double expected = g * (std::sin(b) - mu * std::cos(b));
        EXPECT_NEAR(run.acceleration, expected, 0.01 * expected) << "at " << spot.transpose();
      }
    }
  }
}

// A free sphere rolling down a finely meshed incline crosses dozens of edges. Below
// tan b = 7/2 mu it rolls without slipping, a = 5/7 g sin b, held by the tangential spring
// (which, undamped, also rings about its mean 2/7 m g sin b from the start). On a flat
// mesh the contact is the plane's at every step, so the force must be the plane's too: a
// spring restarted at an edge would drop it to zero there.
TEST(MeshWalls, SphereRollingAcrossEdgesFeelsTheForceItFeelsOnAPlane) {
  const double mu = 0.37, g = 9.81, b = 20.0 * kPi / 180.0, r = 5e-3;
  const Vec3 down(std::cos(b), 0, -std::sin(b)), across = Vec3::UnitY();
  const Vec3 up = down.cross(across);
  const Vec3 origin = Vec3(-0.02, -0.02, 0);
  // Cells of 2 mm, legs shorter than the sphere's radius.
  const Wall mesh = MakeRectangle("floor", origin, down * 0.2, across * 0.04, 0, 100, 20);
  const Vec3 spot = origin + down * 0.0203 + across * 0.0207;
  const InclineRun on_mesh = RunOnIncline(mesh, spot, down, up, mu, false, 0.2);
  const InclineRun on_plane = RunOnIncline(MakePlane("plane", origin, up, 0), spot, down, up, mu, false, 0.2);
  EXPECT_GT(on_mesh.travelled, 0.04);  // about 24 cells, 48 edges
  const double expected = 5.0 / 7.0 * g * std::sin(b);
  EXPECT_NEAR(on_mesh.acceleration, expected, 0.01 * expected);
  ASSERT_EQ(on_mesh.force.size(), on_plane.force.size());
  const double friction = 2.0 / 7.0 * SphereMass(r, 2830.0) * g * std::sin(b);
  double worst = 0.0;
  for (size_t k = 0; k < on_mesh.force.size(); ++k) {
    worst = std::max(worst, std::abs(on_mesh.force[k] - on_plane.force[k]));
  }
  EXPECT_LT(worst, 1e-3 * friction);
}

TEST(Motion, TranslationProfileAcceleratesCruisesAndStopsAfterItsDistance) {
  Motion m;
  m.kind = Motion::Kind::kTranslation;
  m.speed = 0.45;
  m.acceleration = 2.0;
  m.deceleration = 3.0;
  m.distance = 1.0;
  m.start_time = 0.5;
  EXPECT_EQ(m.Progress(0.4), 0.0);
  const double t_acc = 0.45 / 2.0;
  EXPECT_NEAR(m.Progress(0.5 + t_acc), 0.5 * 0.45 * t_acc, 1e-12);
  EXPECT_NEAR(m.Rate(0.5 + t_acc + 0.3), 0.45, 1e-6);
  const double cruise = 1.0 - 0.5 * 0.45 * t_acc - 0.5 * 0.45 * (0.45 / 3.0);
  const double t_end = 0.5 + t_acc + cruise / 0.45 + 0.45 / 3.0;
  EXPECT_NEAR(m.Progress(t_end), 1.0, 1e-9);
  EXPECT_NEAR(m.Progress(t_end + 5.0), 1.0, 1e-12);
  EXPECT_NEAR(m.Rate(t_end + 1.0), 0.0, 1e-9);
}

TEST(Motion, ShuttleGoesForthAndBackWithADwellBetweenStrokes) {
  Motion m;
  m.kind = Motion::Kind::kTranslation;
  m.speed = 0.5;
  m.acceleration = 5.0;
  m.deceleration = 5.0;
  m.distance = 0.4;
  m.start_time = 1.0;
  m.passes = 3;
  m.dwell = 0.05;
  // One stroke: 0.1 s up to speed (0.025 m), 0.35 m at 0.5 m/s (0.7 s), 0.1 s down.
  EXPECT_NEAR(m.LegDuration(), 0.9, 1e-12);
  const double period = 0.95;
  EXPECT_NEAR(m.Progress(1.0 + 0.9), 0.4, 1e-12);    // end of stroke 1
  EXPECT_NEAR(m.Progress(1.0 + 0.925), 0.4, 1e-12);  // dwelling
  EXPECT_NEAR(m.Rate(1.0 + 0.925), 0.0, 1e-9);
  EXPECT_NEAR(m.Rate(1.0 + period + 0.5), -0.5, 1e-6);  // stroke 2 cruises back
  EXPECT_NEAR(m.Progress(1.0 + period + 0.1), 0.4 - 0.025, 1e-12);
  EXPECT_NEAR(m.Progress(1.0 + period + 0.9), 0.0, 1e-12);      // back where it started
  EXPECT_NEAR(m.Rate(1.0 + 2 * period + 0.5), 0.5, 1e-6);       // stroke 3 forth again
  EXPECT_NEAR(m.Progress(1.0 + 3 * period + 1.0), 0.4, 1e-12);  // parked at the far end
  EXPECT_NEAR(m.Rate(1.0 + 3 * period + 1.0), 0.0, 1e-9);
}

TEST(Motion, RotatingMeshMovesItsVerticesAboutTheAxis) {
  Wall flap = MakeRectangle("flap", Vec3(0, 0, 0), Vec3(0.1, 0, 0), Vec3(0, 0.1, 0), 0);
  flap.motion.kind = Motion::Kind::kRotation;
  flap.motion.axis_direction = Vec3::UnitY();
  flap.motion.angular_speed = kPi;  // half a turn per second
  flap.motion.angle = kPi / 2;
  flap.MoveTo(0.25);
  for (const Vec3& v : flap.vertices) {
    if (v.norm() < 1e-12) continue;
    // A quarter of the way to 90 degrees about y: (0.1, y, 0) -> 0.1 (cos 45, y, -sin 45).
    if (std::abs(v.y()) < 1e-12) {
      EXPECT_NEAR(v.x(), 0.1 * std::cos(kPi / 4), 1e-12);
    }
  }
  EXPECT_NEAR(flap.angular_velocity.y(), kPi, 1e-6);
  flap.MoveTo(10.0);
  EXPECT_NEAR(flap.angular_velocity.norm(), 0.0, 1e-6);
}

TEST(ContactHistory, SurvivesNeighbourListRebuilds) {
  // A locked sphere sticking on a 20 degree slope: its tangential spring holds it. With a
  // skin so small that the list is rebuilt every few steps, it must hold it all the same.
  const double r = 5e-3, b = 20.0 * kPi / 180.0;
  const std::string model =
      "normal=hysteretic_linear(restitution=0.3) tangential=coulomb_spring(mu_s=0.5) "
      "body=gravity(gx=" +
      std::to_string(9.81 * std::sin(b)) + ",gz=" + std::to_string(-9.81 * std::cos(b)) + ")";
  const double settled = SphereMass(r, 2830.0) * 9.81 * std::cos(b) / (1e7 * r);
  double travelled[2];
  int64_t builds[2];
  for (int k = 0; k < 2; ++k) {
    SimulationConfig config = Config(model, {MakePlane("floor", Vec3::Zero(), Vec3::UnitZ(), 0)});
    config.skin = k == 0 ? 0.0 : 1e-9;
    ParticleInit p = Sphere(Vec3(0, 0, r - settled), r);
    p.rotation_locked = true;
    auto sim = Simulation::Create(config, {p});
    ASSERT_TRUE(sim.ok());
    ASSERT_TRUE((*sim)->Run(30000).ok());
    travelled[k] = (*sim)->particles().position[0].x();
    builds[k] = (*sim)->neighbour_builds();
  }
  EXPECT_GT(builds[1], 100 * builds[0]);
  EXPECT_LT(std::abs(travelled[1]), 1e-6);
  EXPECT_NEAR(travelled[1], travelled[0], 1e-9);
}

TEST(Domain, ParticlesLeavingItAreRemovedAndReported) {
  SimulationConfig config = Config(kModel);
  config.domain = {{Vec3(-1, -1, -0.01), Vec3(1, 1, 1)}};
  auto sim =
      Simulation::Create(config, {Sphere(Vec3(0, 0, 0.0), 1e-3), Sphere(Vec3(0.5, 0, 0.5), 1e-3)});
  ASSERT_TRUE(sim.ok());
  ASSERT_TRUE((*sim)->Run(static_cast<int64_t>(0.1 / (*sim)->time_step().time_step)).ok());
  ASSERT_EQ((*sim)->removed().size(), 1u);
  EXPECT_EQ((*sim)->removed()[0].id, 0u);
  EXPECT_EQ((*sim)->particles().size(), 1u);
  EXPECT_EQ((*sim)->particles().id[0], 1u);
}

TEST(Stl, AsciiFileLoadsWithSharedVertices) {
  const auto path = std::filesystem::temp_directory_path() / "crosscut_square.stl";
  std::ofstream(path) << "solid square\n"
                         "facet normal 0 0 1\n outer loop\n vertex 0 0 0\n vertex 10 0 0\n vertex "
                         "10 10 0\n endloop\nendfacet\n"
                         "facet normal 0 0 1\n outer loop\n vertex 0 0 0\n vertex 10 10 0\n vertex "
                         "0 10 0\n endloop\nendfacet\n"
                         "endsolid square\n";
  absl::StatusOr<Wall> wall = LoadStl(path.string(), "square", 0, 0.001);
  ASSERT_TRUE(wall.ok()) << wall.status();
  EXPECT_EQ(wall->triangles.size(), 2u);
  EXPECT_EQ(wall->vertices.size(), 4u);
  EXPECT_NEAR(wall->vertices[2].x(), 0.01, 1e-12);
  EXPECT_FALSE(LoadStl("/nonexistent.stl", "x", 0, 1.0).ok());
}

TEST(ClosestPoint, NamesTheFeature) {
  const Vec3 a(0, 0, 0), b(1, 0, 0), c(0, 1, 0);
  EXPECT_EQ(ClosestPointOnTriangle(Vec3(0.2, 0.2, 1), a, b, c).feature, Feature::kFace);
  EXPECT_EQ(ClosestPointOnTriangle(Vec3(0.5, -1, 1), a, b, c).feature, Feature::kEdge);
  EXPECT_EQ(ClosestPointOnTriangle(Vec3(-1, -1, 1), a, b, c).feature, Feature::kVertex);
  EXPECT_TRUE(ClosestPointOnTriangle(Vec3(0.2, 0.2, 1), a, b, c).point.isApprox(Vec3(0.2, 0.2, 0)));
}

TEST(Materials, InteractionPairsCarryTheirOwnCoefficients) {
  // Particle on a floor of another material whose pair friction is 0: it slides freely on
  // a slope where the model's default friction would hold it.
  SimulationConfig config = Config(
      "normal=hysteretic_linear(restitution=0.3) tangential=coulomb_spring(mu_s=0.9) "
      "body=gravity(gx=2,gz=-9.81)");
  config.materials.push_back({"ice", 1000.0, 1e7, 0.3});
  config.walls = {MakePlane("floor", Vec3::Zero(), Vec3::UnitZ(), 1)};
  config.overrides = {{0, 1, "mu_s", 0.0}};
  const double r = 5e-3;
  ParticleInit p = Sphere(Vec3(0, 0, r), r);
  p.rotation_locked = true;
  auto sim = Simulation::Create(config, {p});
  ASSERT_TRUE(sim.ok()) << sim.status();
  ASSERT_TRUE((*sim)->Run(20000).ok());
  const double t = (*sim)->time();
  EXPECT_NEAR((*sim)->particles().velocity[0].x(), 2.0 * t, 0.02 * 2.0 * t);
  config.overrides = {{0, 1, "mu_s", 11.0}};
  auto bad = Simulation::Create(config, {p});
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(std::string(bad.status().message()).find("mu_s=11 must be in [0, 10]"),
            std::string::npos)
      << bad.status();
}

}  // namespace
}  // namespace dem

namespace dem {
namespace {

TEST(Stl, BinaryFileLoads) {
  const auto path = std::filesystem::temp_directory_path() / "crosscut_triangle.stl";
  {
    std::ofstream out(path, std::ios::binary);
    const std::string header(80, ' ');
    out.write(header.data(), 80);
    const uint32_t count = 1;
    out.write(reinterpret_cast<const char*>(&count), 4);
    const float record[12] = {0, 0, 1, 0, 0, 0, 2, 0, 0, 0, 3, 0};
    out.write(reinterpret_cast<const char*>(record), sizeof record);
    const uint16_t attributes = 0;
    out.write(reinterpret_cast<const char*>(&attributes), 2);
  }
  absl::StatusOr<Wall> wall = LoadStl(path.string(), "triangle", 0, 0.5);
  ASSERT_TRUE(wall.ok()) << wall.status();
  ASSERT_EQ(wall->triangles.size(), 1u);
  EXPECT_NEAR(wall->vertices[wall->triangles[0][1]].x(), 1.0, 1e-12);
  EXPECT_NEAR(wall->vertices[wall->triangles[0][2]].y(), 1.5, 1e-12);
}

}  // namespace
}  // namespace dem

namespace dem {
namespace {

TEST(Removal, ParticlesTakenOutByIdLeaveWithinSixtyFourStepsEvenAtRest) {
  // Spheres resting on a floor never trigger a list build on their own.
  std::vector<ParticleInit> spheres;
  for (int k = 0; k < 6; ++k) spheres.push_back(Sphere(Vec3(0.02 * k, 0, 0.005), 0.005));
  auto sim = Simulation::Create(
      Config(kModel, {MakePlane("floor", Vec3::Zero(), Vec3::UnitZ(), 0)}), spheres);
  ASSERT_TRUE(sim.ok()) << sim.status();
  Simulation& s = **sim;
  ASSERT_TRUE(s.Run(2000).ok());
  s.RemoveParticles({1, 4, 99});  // 99 does not exist: ignored
  ASSERT_TRUE(s.Run(64).ok());
  EXPECT_EQ(s.particles().size(), 4u);
  ASSERT_EQ(s.removed().size(), 2u);
  EXPECT_EQ(s.removed()[0].id + s.removed()[1].id, 5u);
  for (uint32_t id : s.particles().id) EXPECT_TRUE(id != 1 && id != 4);
  s.ClearRemoved();
  EXPECT_TRUE(s.removed().empty());
}

// Columns of touching spheres standing exactly one neighbour-list cell apart: every
// sphere lies on a cell boundary in x and y, where a cell index computed two ways (by
// division and by multiplication with the inverse) can round to different cells. Each
// column of three spheres has two touching pairs, whatever the rounding.
TEST(NeighbourList, SpheresOnCellBoundariesKeepEveryContact) {
  const double r = 2.5e-3;
  const double cell = 2.0 * r + 0.0 + r;  // the grid's cell: smallest diameter + skin (r)
  const double spacing = 2.0 * r * (1.0 - 1e-4);  // along a column: just overlapping
  const int columns = 16;  // at 2.5 mm, columns 11 and 15 sit where the two ways disagree
  std::vector<ParticleInit> spheres;
  for (int i = 0; i < columns; ++i) {
    for (int j = 0; j < columns; ++j) {
      for (int k = 0; k < 3; ++k) spheres.push_back(Sphere(Vec3(i * cell, j * cell, k * spacing), r));
    }
  }
  auto sim = Simulation::Create(Config("normal=hysteretic_linear(restitution=0.3)"), spheres);
  ASSERT_TRUE(sim.ok()) << sim.status();
  EXPECT_EQ((*sim)->contacts().particle_particle, 2 * columns * columns);
  ASSERT_TRUE((*sim)->Run(100).ok());
  EXPECT_EQ((*sim)->contacts().particle_particle, 2 * columns * columns);
}

// A cloud of three sizes, mostly the smallest, dense enough that a quarter of its spheres
// overlap a neighbour: the list finds every overlapping pair a test of all pairs finds,
// at the start and after the cloud has moved and the list has been rebuilt.
TEST(NeighbourList, FindsEveryOverlappingPairOfAPolydisperseCloudThatATestOfAllPairsFinds) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> coordinate(0.0, 0.04), pick(0.0, 1.0);
  std::vector<ParticleInit> spheres;
  for (int k = 0; k < 1500; ++k) {
    const double u = pick(rng);
    const double r = u < 0.85 ? 1.0e-3 : (u < 0.95 ? 1.6e-3 : 3.0e-3);
    spheres.push_back(Sphere(Vec3(coordinate(rng), coordinate(rng), coordinate(rng)), r));
  }
  const auto all_pairs = [](const ParticleStore& p) {
    int64_t overlapping = 0;
    for (size_t a = 0; a < p.size(); ++a) {
      for (size_t b = a + 1; b < p.size(); ++b) {
        const double reach = p.radius[a] + p.radius[b];
        if ((p.position[a] - p.position[b]).squaredNorm() < reach * reach) ++overlapping;
      }
    }
    return overlapping;
  };
  auto sim =
      Simulation::Create(Config("normal=hysteretic_linear(restitution=0.3) body=gravity"), spheres);
  ASSERT_TRUE(sim.ok()) << sim.status();
  Simulation& s = **sim;
  const int64_t at_start = all_pairs(s.particles());
  ASSERT_GT(at_start, 300);
  EXPECT_EQ(s.contacts().particle_particle, at_start);
  ASSERT_TRUE(s.Run(3000).ok());
  ASSERT_GT(s.neighbour_builds(), 2);
  EXPECT_EQ(s.contacts().particle_particle, all_pairs(s.particles()));
}

TEST(WallMotion, CanBeSetBeforeTheWallMovesAndNotAfter) {
  Wall plate = MakeRectangle("plate", Vec3(0, 0, 0.1), Vec3(0.1, 0, 0), Vec3(0, 0.1, 0), 0);
  auto sim = Simulation::Create(Config(kModel, {plate}), {Sphere(Vec3(0.5, 0.5, 0.5), 0.005)});
  ASSERT_TRUE(sim.ok()) << sim.status();
  Simulation& s = **sim;
  ASSERT_TRUE(s.Run(100).ok());
  Motion lift;
  lift.kind = Motion::Kind::kTranslation;
  lift.direction = Vec3::UnitZ();
  lift.speed = 0.2;
  lift.start_time = s.time() - 1e-9;
  EXPECT_EQ(s.SetWallMotion(0, lift).code(), absl::StatusCode::kInvalidArgument);  // in the past
  lift.start_time = s.time();
  ASSERT_TRUE(s.SetWallMotion(0, lift).ok());
  const double started = s.time();
  ASSERT_TRUE(s.Run(1000).ok());
  EXPECT_NEAR(s.walls()[0].vertices[0].z(), 0.1 + 0.2 * (s.time() - started), 1e-9);
  EXPECT_EQ(s.SetWallMotion(0, lift).code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_EQ(s.SetWallMotion(5, lift).code(), absl::StatusCode::kInvalidArgument);
}

TEST(WallMotion, AShuttleEndsAfterAnEarlierLegIfToldDuringTheDwellAndNotOnceTheNextLegBegan) {
  Wall plate = MakeRectangle("plate", Vec3(0, 0, 0.1), Vec3(0.1, 0, 0), Vec3(0, 0.1, 0), 0);
  auto sim = Simulation::Create(Config(kModel, {plate}), {Sphere(Vec3(0.5, 0.5, 0.5), 0.005)});
  ASSERT_TRUE(sim.ok()) << sim.status();
  Simulation& s = **sim;
  Motion shuttle;  // legs of 0.9 s (as in Motion.ShuttleGoesForth...), 0.05 s dwell
  shuttle.kind = Motion::Kind::kTranslation;
  shuttle.speed = 0.5;
  shuttle.acceleration = shuttle.deceleration = 5.0;
  shuttle.distance = 0.4;
  shuttle.passes = 5;
  shuttle.dwell = 0.05;
  shuttle.start_time = s.time();
  ASSERT_TRUE(s.SetWallMotion(0, shuttle).ok());
  const double start = s.time(), dt = s.time_step().time_step;
  // Into the dwell after leg 2: the plate is back where it started.
  ASSERT_TRUE(s.Run(static_cast<int64_t>(std::ceil((2 * 0.95 - 0.025) / dt))).ok());
  EXPECT_EQ(s.EndShuttleAfterPass(0, 0).code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(s.EndShuttleAfterPass(0, 6).code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(s.EndShuttleAfterPass(0, 1).code(), absl::StatusCode::kFailedPrecondition);
  ASSERT_TRUE(s.EndShuttleAfterPass(0, 2).ok());
  EXPECT_EQ(s.walls()[0].motion.passes, 2);
  // Where leg 3 would have carried it 0.4 m along x, it stays put.
  ASSERT_TRUE(s.Run(static_cast<int64_t>(std::ceil(0.6 / dt))).ok());
  EXPECT_GT(s.time() - start, 2 * 0.95 + 0.5);
  EXPECT_NEAR(s.walls()[0].vertices[0].x(), 0.0, 1e-12);
  EXPECT_EQ(s.EndShuttleAfterPass(5, 1).code(), absl::StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace dem
