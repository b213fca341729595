#include "dem/measure/angle_measurement.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include "absl/strings/str_format.h"

namespace dem {
namespace {

// Synthetic beds built analytically: a volume of known shape (a cone, a ramp, a flat
// layer) filled by a jittered cubic lattice of cells of pitch 1.1 largest diameters.
// Each cell takes one of the paper's five sizes, with the paper's mass fractions, and
// holds a k x k x k sub-lattice of spheres of that size (k = 6 for 2.5 mm, 2 for 6.3
// mm, 1 for the others), each jittered inside its sub-cell: spheres never overlap. A
// sphere is kept when it lies wholly inside the volume, so the envelope of the spheres
// is the surface of known angle, as a settled bed's would be, and the top layer holds
// every size.

constexpr double kDiameters[] = {0.0025, 0.0063, 0.0100, 0.0133, 0.0150};  // paper Table 4
constexpr double kMassFractions[] = {0.25, 0.25, 0.30, 0.15, 0.05};        // paper Table 4
constexpr double kLargestDiameter = 0.0150;
constexpr double kPitch = 1.1 * kLargestDiameter;
constexpr double kTolDeg = 0.5;  // acceptance: within half a degree

double Rad(double deg) { return deg * kPi / 180.0; }

// Uniform [0, 1) from the 53 high bits, so the numbers do not depend on the standard
// library's distribution implementation.
class Uniform {
 public:
  explicit Uniform(uint64_t seed) : rng_(seed) {}
  double operator()() { return static_cast<double>(rng_() >> 11) * 0x1.0p-53; }
  double In(double lo, double hi) { return lo + (hi - lo) * (*this)(); }

 private:
  std::mt19937_64 rng_;
};

int SubCells(int size) {
  return std::max(1, static_cast<int>(std::floor(kPitch / (1.1 * kDiameters[size]))));
}

// A size drawn so that the cells' solid mass follows kMassFractions.
int DrawSize(Uniform& u) {
  double weight[5], total = 0.0;
  for (int i = 0; i < 5; ++i) {
    const double k = SubCells(i);
    weight[i] = kMassFractions[i] / (k * k * k * std::pow(kDiameters[i], 3));
    total += weight[i];
  }
  double pick = u() * total;
  for (int i = 0; i < 4; ++i) {
    if ((pick -= weight[i]) < 0.0) return i;
  }
  return 4;
}

// Fills the box [lo, hi] (lattice phase random): `size_of(cell centre, u)` chooses each
// cell's size, `inside(centre, radius)` keeps a sphere.
std::vector<SurfaceParticle> Fill(const Vec3& lo, const Vec3& hi, uint64_t seed,
                                  const std::function<int(const Vec3&, Uniform&)>& size_of,
                                  const std::function<bool(const Vec3&, double)>& inside) {
  Uniform u(seed);
  const Vec3 start = lo - kPitch * Vec3(u(), u(), u());
  std::vector<SurfaceParticle> out;
  const Eigen::Vector3i cells = ((hi - start) / kPitch).array().floor().cast<int>() + 1;
  for (int ix = 0; ix < cells.x(); ++ix) {
    for (int iy = 0; iy < cells.y(); ++iy) {
      for (int iz = 0; iz < cells.z(); ++iz) {
        const Vec3 corner = start + kPitch * Vec3(ix, iy, iz);
        const int size = size_of(corner + Vec3::Constant(0.5 * kPitch), u);
        const double d = kDiameters[size];
        const int k = SubCells(size);
        const double sub = kPitch / k, play = 0.5 * (sub - d);
        for (int i = 0; i < k; ++i) {
          for (int j = 0; j < k; ++j) {
            for (int l = 0; l < k; ++l) {
              const Vec3 p = corner + sub * Vec3(i + 0.5, j + 0.5, l + 0.5) +
                             Vec3(u.In(-play, play), u.In(-play, play), u.In(-play, play));
              if (inside(p, 0.5 * d)) out.push_back({p, 0.5 * d});
            }
          }
        }
      }
    }
  }
  return out;
}

int MixedSizes(const Vec3&, Uniform& u) { return DrawSize(u); }

// A full cone of slope `angle_deg` and base radius `base` standing on the floor z =
// `floor`, axis vertical through `centre`.
std::vector<SurfaceParticle> Cone(double angle_deg, double base, const Vec3& centre, uint64_t seed,
                                  double floor = 0.0) {
  const double t = std::tan(Rad(angle_deg)), c = std::cos(Rad(angle_deg));
  const double apex = base * t;
  const Vec3 axis(centre.x(), centre.y(), floor);
  // Whole sphere above the floor and under the cone surface (perpendicular distance to
  // the generating line >= r).
  auto inside = [&](const Vec3& p, double r) {
    const double rho = std::hypot(p.x() - axis.x(), p.y() - axis.y()), z = p.z() - floor;
    return z - r >= 0.0 && (apex - rho * t - z) * c >= r;
  };
  return Fill(axis - Vec3(base, base, 0), axis + Vec3(base, base, apex), seed, MixedSizes, inside);
}

// A heap as real ones end: the cone's flank, a flat cap at 85 % of the apex height, and
// an apron of run-out particles (10 % of the apex height thick) reaching 1.3 bases out.
std::vector<SurfaceParticle> CappedConeOnApron(double angle_deg, double base, uint64_t seed) {
  const double t = std::tan(Rad(angle_deg)), c = std::cos(Rad(angle_deg));
  const double apex = base * t, cap = 0.85 * apex, apron = 0.1 * apex, reach = 1.3 * base;
  auto inside = [&](const Vec3& p, double r) {
    const double rho = std::hypot(p.x(), p.y());
    const bool in_cone = (apex - rho * t - p.z()) * c >= r && p.z() + r <= cap;
    const bool in_apron = p.z() + r <= apron && rho + r <= reach;
    return p.z() - r >= 0.0 && (in_cone || in_apron);
  };
  return Fill(Vec3(-reach, -reach, 0), Vec3(reach, reach, cap), seed, MixedSizes, inside);
}

// A bed in a box with side walls y = 0 and y = width, back wall x = 0, front wall x =
// `length` and floor z = 0, whose top descends along +x at `angle_deg` from height
// `top` at the back wall (and ends on the floor if it reaches it); then turned about z
// by `turn_deg`.
std::vector<SurfaceParticle> Ramp(double angle_deg, double length, double width, double top,
                                  uint64_t seed, double turn_deg = 0.0) {
  const double t = std::tan(Rad(angle_deg)), c = std::cos(Rad(angle_deg));
  auto inside = [&](const Vec3& p, double r) {
    return p.x() - r >= 0.0 && p.x() + r <= length && p.y() - r >= 0.0 && p.y() + r <= width &&
           p.z() - r >= 0.0 && (top - p.x() * t - p.z()) * c >= r;
  };
  std::vector<SurfaceParticle> out =
      Fill(Vec3::Zero(), Vec3(length, width, top), seed, MixedSizes, inside);
  const Eigen::Matrix3d turn = Eigen::AngleAxisd(Rad(turn_deg), Vec3::UnitZ()).toRotationMatrix();
  for (SurfaceParticle& p : out) p.position = turn * p.position;
  return out;
}

// A flat layer of thickness `depth` on the floor z = 0 over [x0, x1] x [y0, y1].
std::vector<SurfaceParticle> FlatBed(double x0, double x1, double y0, double y1, double depth,
                                     uint64_t seed) {
  auto inside = [&](const Vec3& p, double r) {
    return p.x() - r >= x0 && p.x() + r <= x1 && p.y() - r >= y0 && p.y() + r <= y1 &&
           p.z() - r >= 0.0 && p.z() + r <= depth;
  };
  return Fill(Vec3(x0, y0, 0.0), Vec3(x1, y1, depth), seed, MixedSizes, inside);
}

// One layer of spheres touching a surface from below: on a jittered square grid of
// surface points (pitch kPitch), the sphere at surface point s with outward unit normal
// n has radius r = radius_of(fraction of the flank from its top, 0..1) and centre s - r n.
// Its top then lies r (1 / cos(angle) - 1) under the surface, its centre r / cos(angle).
double GradedRadius(double flank_fraction) {
  const double f = std::clamp((flank_fraction - 0.2) / 0.6, 0.0, 1.0);
  return 0.5 * (kDiameters[0] + f * (kDiameters[4] - kDiameters[0]));
}

std::vector<SurfaceParticle> TouchingLayerOnCone(double angle_deg, double base, uint64_t seed) {
  Uniform u(seed);
  const double t = std::tan(Rad(angle_deg)), s = std::sin(Rad(angle_deg)),
               c = std::cos(Rad(angle_deg));
  std::vector<SurfaceParticle> out;
  const int cells = static_cast<int>(std::ceil(2.0 * base / kPitch));
  for (int ix = 0; ix < cells; ++ix) {
    for (int iy = 0; iy < cells; ++iy) {
      const double px = -base + (ix + u()) * kPitch, py = -base + (iy + u()) * kPitch;
      const double rho = std::hypot(px, py);
      if (rho > base || rho == 0.0) continue;
      const double r = GradedRadius(rho / base);
      const Vec3 surface(px, py, (base - rho) * t);
      const Vec3 normal(s * px / rho, s * py / rho, c);
      const Vec3 centre = surface - r * normal;
      if (centre.z() - r >= 0.0) out.push_back({centre, r});
    }
  }
  return out;
}

std::vector<SurfaceParticle> TouchingLayerOnRamp(double angle_deg, double length, double width,
                                                 double top, uint64_t seed) {
  Uniform u(seed);
  const double t = std::tan(Rad(angle_deg)), s = std::sin(Rad(angle_deg)),
               c = std::cos(Rad(angle_deg));
  std::vector<SurfaceParticle> out;
  const int along = static_cast<int>(std::ceil(length / kPitch));
  const int across = static_cast<int>(std::ceil(width / kPitch));
  for (int ix = 0; ix < along; ++ix) {
    for (int iy = 0; iy < across; ++iy) {
      const double px = (ix + u()) * kPitch, py = (iy + u()) * kPitch;
      if (px > length || py > width) continue;
      const double r = GradedRadius(px / length);
      const Vec3 centre = Vec3(px, py, top - px * t) - r * Vec3(s, 0.0, c);
      if (centre.z() - r >= 0.0) out.push_back({centre, r});
    }
  }
  return out;
}

std::vector<SurfaceParticle> WithZeroRadius(std::vector<SurfaceParticle> particles) {
  for (SurfaceParticle& p : particles) p.radius = 0.0;
  return particles;
}

void Print(const std::string& what, double truth, const AngleMeasurement& m) {
  std::printf(
      "[ measured ] %s: true %.2f deg, measured %.3f deg (error %+.3f), spread %.3f, "
      "min R^2 %.4f, %d fits%s%s\n",
      what.c_str(), truth, m.angle_deg, m.angle_deg - truth, m.spread_deg, m.min_r_squared,
      m.sectors_used, m.valid ? "" : ", INVALID: ", m.note.c_str());
}

HeapOptions HeapAt(const Vec3& axis) {
  HeapOptions o;
  o.axis_point = axis;
  return o;
}

// The shear box of the paper (400 mm long, 300 mm wide) seen from above.
SlopeOptions ShearBox(double length = 0.4, double width = 0.3) {
  SlopeOptions o;
  o.across_min = 0.0;
  o.across_max = width;
  o.along_min = 0.0;
  o.along_max = length;
  return o;
}

// The acceptance bound holds for the mean of three replicate beds (the lab repeats each
// test three times); one bed alone must be within twice that.
constexpr int kReplicates = 3;
constexpr double kSingleBedTolDeg = 2.0 * kTolDeg;

// --- heap ------------------------------------------------------------------------------

TEST(HeapAngle, SyntheticConeOfKnownAngleIsMeasuredWithinHalfADegree) {
  // Cones 0.7 m across (47 largest diameters), the paper's sizes and mass fractions.
  for (double angle : {25.0, 35.0, 45.0}) {
    SCOPED_TRACE(angle);
    double sum = 0.0;
    for (int replicate = 0; replicate < kReplicates; ++replicate) {
      SCOPED_TRACE(replicate);
      const std::vector<SurfaceParticle> cone =
          Cone(angle, 0.35, Vec3::Zero(), 100 * replicate + static_cast<uint64_t>(angle));
      absl::StatusOr<AngleMeasurement> m = MeasureHeapAngle(cone, HeapAt(Vec3::Zero()));
      ASSERT_TRUE(m.ok()) << m.status();
      Print(absl::StrFormat("cone %.0f deg #%d, %d particles", angle, replicate, cone.size()),
            angle, *m);
      EXPECT_TRUE(m->valid) << m->note;
      EXPECT_EQ(m->sectors_used, 8);
      ASSERT_EQ(m->fits.size(), 8u);
      EXPECT_NEAR(m->angle_deg, angle, kSingleBedTolDeg);
      EXPECT_LT(m->spread_deg, 1.5);
      EXPECT_GT(m->min_r_squared, 0.8);
      for (const LineFit& f : m->fits) {
        EXPECT_LT(f.slope, 0.0);  // a heap descends away from its axis
        EXPECT_GE(f.points, 3);
      }
      sum += m->angle_deg;
    }
    std::printf("[ measured ] cone %.0f deg: mean of %d beds %.3f deg (error %+.3f)\n", angle,
                kReplicates, sum / kReplicates, sum / kReplicates - angle);
    EXPECT_NEAR(sum / kReplicates, angle, kTolDeg);
  }
}

TEST(HeapAngle, SphereTopsNotCentresDefineTheSurface) {
  // A heap segregates: fines near the top, 15 mm spheres at the toe. With every sphere
  // touching the cone from below, the centres lie deeper at the toe (r / cos(angle))
  // than near the top, which steepens a line through them by about 1.4 deg; the tops
  // lie under the surface by only r (1 / cos(angle) - 1).
  const double angle = 35.0;
  const std::vector<SurfaceParticle> layer = TouchingLayerOnCone(angle, 0.35, 7);
  absl::StatusOr<AngleMeasurement> tops = MeasureHeapAngle(layer, HeapAt(Vec3::Zero()));
  HeapOptions by_centre = HeapAt(Vec3::Zero());
  by_centre.bin_width = kLargestDiameter;
  absl::StatusOr<AngleMeasurement> centres = MeasureHeapAngle(WithZeroRadius(layer), by_centre);
  ASSERT_TRUE(tops.ok()) << tops.status();
  ASSERT_TRUE(centres.ok()) << centres.status();
  Print("graded touching layer on a cone, tops", angle, *tops);
  Print("graded touching layer on a cone, centres (control)", angle, *centres);
  EXPECT_TRUE(tops->valid) << tops->note;
  EXPECT_NEAR(tops->angle_deg, angle, kTolDeg);
  EXPECT_GT(centres->angle_deg, angle + kTolDeg);
}

TEST(HeapAngle, OnlyTheFlankWithinTheHeightBandIsFitted) {
  // The default band [0.2, 0.8] of the height lies on the flank; the whole height
  // [0, 1] takes in the flat cap and the apron too, and flattens the line.
  const double angle = 35.0;
  const std::vector<SurfaceParticle> heap = CappedConeOnApron(angle, 0.35, 17);
  absl::StatusOr<AngleMeasurement> flank = MeasureHeapAngle(heap, HeapAt(Vec3::Zero()));
  ASSERT_TRUE(flank.ok()) << flank.status();
  Print("capped cone on an apron, band [0.2, 0.8]", angle, *flank);
  EXPECT_TRUE(flank->valid) << flank->note;
  EXPECT_NEAR(flank->angle_deg, angle, kSingleBedTolDeg);

  HeapOptions whole = HeapAt(Vec3::Zero());
  whole.low_fraction = 0.0;
  whole.high_fraction = 1.0;
  absl::StatusOr<AngleMeasurement> all = MeasureHeapAngle(heap, whole);
  ASSERT_TRUE(all.ok()) << all.status();
  Print("capped cone on an apron, band [0, 1] (control)", angle, *all);
  EXPECT_LT(all->angle_deg, angle - 5.0);
}

TEST(HeapAngle, AxisPointOffTheOriginIsUsed) {
  const double angle = 35.0;
  const Vec3 centre(0.7, -0.4, 0.0);
  const std::vector<SurfaceParticle> cone = Cone(angle, 0.35, centre, 4242);
  // Only x and y of axis_point matter.
  absl::StatusOr<AngleMeasurement> m = MeasureHeapAngle(cone, HeapAt(Vec3(0.7, -0.4, 5.0)));
  ASSERT_TRUE(m.ok()) << m.status();
  Print("cone 35 deg about (0.7, -0.4)", angle, *m);
  EXPECT_TRUE(m->valid) << m->note;
  EXPECT_EQ(m->sectors_used, 8);
  EXPECT_NEAR(m->angle_deg, angle, kSingleBedTolDeg);
  EXPECT_LT(m->spread_deg, 1.5);

  // The same bed built about the origin measures the same (up to rounding at bin edges).
  absl::StatusOr<AngleMeasurement> at_origin =
      MeasureHeapAngle(Cone(angle, 0.35, Vec3::Zero(), 4242), HeapAt(Vec3::Zero()));
  ASSERT_TRUE(at_origin.ok()) << at_origin.status();
  EXPECT_NEAR(m->angle_deg, at_origin->angle_deg, 0.05);

  // About the origin the whole heap lies in one or two sectors: refused as invalid.
  absl::StatusOr<AngleMeasurement> wrong = MeasureHeapAngle(cone, HeapAt(Vec3::Zero()));
  ASSERT_TRUE(wrong.ok()) << wrong.status();
  Print("cone about (0.7, -0.4) measured about the origin", angle, *wrong);
  EXPECT_FALSE(wrong->valid);
  EXPECT_NE(wrong->note.find("of 8 sectors gave a fit"), std::string::npos) << wrong->note;
}

TEST(HeapAngle, MisplacedAxisFlattensTheAngleAndShowsInSpreadAndRSquared) {
  const double angle = 35.0;
  const std::vector<SurfaceParticle> cone = Cone(angle, 0.35, Vec3::Zero(), 99);
  absl::StatusOr<AngleMeasurement> right = MeasureHeapAngle(cone, HeapAt(Vec3::Zero()));
  absl::StatusOr<AngleMeasurement> off = MeasureHeapAngle(cone, HeapAt(Vec3(0.1, 0.0, 0.0)));
  ASSERT_TRUE(right.ok() && off.ok());
  Print("cone 35 deg, axis right", angle, *right);
  Print("cone 35 deg, axis 0.1 m off", angle, *off);
  EXPECT_LT(off->angle_deg, angle - 1.0);
  EXPECT_GT(off->spread_deg, 1.0);
  EXPECT_GT(off->spread_deg, 2.0 * right->spread_deg);
  EXPECT_LT(off->min_r_squared, right->min_r_squared);
}

TEST(HeapAngle, FloorAndMaxRadiusAreHonoured) {
  // A cone standing on a floor at z = -0.3, with a row of stray particles far from the
  // axis at mid-height (as if held on a ledge): measured with floor_z = -0.3 and a
  // max_radius that leaves the strays out.
  const double angle = 30.0;
  std::vector<SurfaceParticle> cone = Cone(angle, 0.35, Vec3::Zero(), 5, -0.3);
  for (int k = 0; k < 20; ++k) cone.push_back({Vec3(0.6 + 0.02 * k, 0.1, -0.2), 0.0075});
  HeapOptions o = HeapAt(Vec3::Zero());
  o.floor_z = -0.3;
  o.max_radius = 0.5;
  absl::StatusOr<AngleMeasurement> m = MeasureHeapAngle(cone, o);
  ASSERT_TRUE(m.ok()) << m.status();
  Print("cone 30 deg on the floor z = -0.3", angle, *m);
  EXPECT_TRUE(m->valid) << m->note;
  EXPECT_NEAR(m->angle_deg, angle, kSingleBedTolDeg);

  // Control: without max_radius the strays flatten sector 0.
  o.max_radius = 0.0;
  absl::StatusOr<AngleMeasurement> strays = MeasureHeapAngle(cone, o);
  ASSERT_TRUE(strays.ok()) << strays.status();
  Print("cone 30 deg on the floor z = -0.3, strays kept", angle, *strays);
  EXPECT_LT(strays->fits[0].angle_deg, angle - 5.0);
}

TEST(HeapAngle, FlatBedMeasuresNearlyZeroOverItsWholeHeight) {
  // A 60 mm layer wider than the disc measured (so no bin lies at its edge).
  const std::vector<SurfaceParticle> bed = FlatBed(-0.4, 0.4, -0.4, 0.4, 0.06, 11);
  HeapOptions o = HeapAt(Vec3::Zero());
  o.low_fraction = 0.0;
  o.high_fraction = 1.0;
  o.max_radius = 0.35;
  absl::StatusOr<AngleMeasurement> m = MeasureHeapAngle(bed, o);
  ASSERT_TRUE(m.ok()) << m.status();
  Print("flat bed, heap measurement over [0, 1] of the height", 0.0, *m);
  EXPECT_TRUE(m->valid) << m->note;
  EXPECT_LT(m->angle_deg, kSingleBedTolDeg);  // atan(|slope|) of noise: one bed's precision

  // With the default band [0.2, 0.8] a flat bed has no flank to measure: no valid angle
  // (rather than a made-up one).
  o.low_fraction = 0.2;
  o.high_fraction = 0.8;
  absl::StatusOr<AngleMeasurement> flank = MeasureHeapAngle(bed, o);
  ASSERT_TRUE(flank.ok()) << flank.status();
  Print("flat bed, default band", 0.0, *flank);
  EXPECT_FALSE(flank->valid);
}

TEST(HeapAngle, HeapCoveringFewerThanHalfTheSectorsIsInvalid) {
  // Keep only the azimuths [0, 135) deg: sectors 0, 1, 2 of 8 fit, the others are empty.
  std::vector<SurfaceParticle> part;
  for (const SurfaceParticle& p : Cone(35.0, 0.35, Vec3::Zero(), 8)) {
    const double phi = std::atan2(p.position.y(), p.position.x());
    if (phi >= 0.0 && phi < Rad(135.0)) part.push_back(p);
  }
  absl::StatusOr<AngleMeasurement> m = MeasureHeapAngle(part, HeapAt(Vec3::Zero()));
  ASSERT_TRUE(m.ok()) << m.status();
  EXPECT_FALSE(m->valid);
  EXPECT_EQ(m->sectors_used, 3);
  ASSERT_EQ(m->fits.size(), 8u);
  for (int k = 0; k < 8; ++k) {
    SCOPED_TRACE(k);
    if (k < 3) {
      EXPECT_GE(m->fits[k].points, 3);
      EXPECT_NEAR(m->fits[k].angle_deg, 35.0, 3.0);
    } else {
      EXPECT_EQ(m->fits[k].points, 0);
      EXPECT_TRUE(std::isnan(m->fits[k].angle_deg));
    }
  }
  EXPECT_NEAR(m->angle_deg,
              (m->fits[0].angle_deg + m->fits[1].angle_deg + m->fits[2].angle_deg) / 3, 1e-12);
  EXPECT_EQ(m->note.rfind("3 of 8 sectors gave a fit", 0), 0u) << m->note;
  EXPECT_NE(m->note.find("at least 4 needed"), std::string::npos) << m->note;

  // Cut into 6 sectors, the same part covers half of them: 0 and 1 fully, 2 in part.
  HeapOptions six = HeapAt(Vec3::Zero());
  six.sectors = 6;
  absl::StatusOr<AngleMeasurement> m6 = MeasureHeapAngle(part, six);
  ASSERT_TRUE(m6.ok()) << m6.status();
  EXPECT_EQ(m6->sectors_used, 3);
  EXPECT_TRUE(m6->valid) << m6->note;
  EXPECT_TRUE(m6->note.empty());
}

TEST(HeapAngle, ParticleStoreGivesTheSameMeasurement) {
  const std::vector<SurfaceParticle> cone = Cone(30.0, 0.25, Vec3::Zero(), 3);
  ParticleStore store;
  for (size_t k = 0; k < cone.size(); ++k) {
    ParticleInit init;
    init.position = cone[k].position;
    init.radius = cone[k].radius;
    store.Add(init, 2700.0, static_cast<uint32_t>(k));
  }
  absl::StatusOr<AngleMeasurement> a = MeasureHeapAngle(cone, HeapAt(Vec3::Zero()));
  absl::StatusOr<AngleMeasurement> b = MeasureHeapAngle(store, HeapAt(Vec3::Zero()));
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_EQ(a->angle_deg, b->angle_deg);
  EXPECT_EQ(a->spread_deg, b->spread_deg);
}

TEST(HeapAngle, BadOptionsAreRefusedNamingTheField) {
  const std::vector<SurfaceParticle> cone = Cone(30.0, 0.2, Vec3::Zero(), 1);
  struct Case {
    std::function<void(HeapOptions&)> change;
    std::string expected;
  };
  const std::vector<Case> cases = {
      {[](HeapOptions& o) { o.sectors = 0; }, "heap angle: sectors=0 must be in [1, 360]"},
      {[](HeapOptions& o) { o.sectors = 361; }, "heap angle: sectors=361 must be in [1, 360]"},
      {[](HeapOptions& o) { o.low_fraction = -0.1; }, "low_fraction=-0.1 must be in [0, 1)"},
      {[](HeapOptions& o) { o.high_fraction = 1.5; }, "high_fraction=1.5 must be in (0, 1]"},
      {[](HeapOptions& o) { o.low_fraction = 0.8; },
       "low_fraction=0.8 must be < high_fraction=0.8"},
      {[](HeapOptions& o) { o.bin_width = -0.01; }, "bin_width=-0.01 must be finite and >= 0"},
      {[](HeapOptions& o) { o.max_radius = -1; }, "max_radius=-1 must be finite and >= 0"},
      {[](HeapOptions& o) { o.floor_z = NAN; }, "floor_z=nan must be finite"},
      {[](HeapOptions& o) { o.floor_z = 1.0; }, "floor_z=1 must be below the highest particle top"},
      {[](HeapOptions& o) { o.axis_point = Vec3::Constant(NAN); },
       "axis_point=(nan, nan, nan) must have finite x and y"},
      {[](HeapOptions& o) {
         o.max_radius = 1e-9;
         o.axis_point = Vec3(5, 5, 0);
       },
       "max_radius=1e-09 m leaves no particle"},
  };
  for (const Case& c : cases) {
    HeapOptions o = HeapAt(Vec3::Zero());
    c.change(o);
    absl::StatusOr<AngleMeasurement> m = MeasureHeapAngle(cone, o);
    ASSERT_FALSE(m.ok()) << c.expected;
    EXPECT_EQ(m.status().code(), absl::StatusCode::kInvalidArgument);
    EXPECT_NE(std::string(m.status().message()).find(c.expected), std::string::npos)
        << m.status().message() << "\n  expected: " << c.expected;
  }
  // The axis point is required: its default is refused.
  absl::StatusOr<AngleMeasurement> unset = MeasureHeapAngle(cone, HeapOptions{});
  ASSERT_FALSE(unset.ok());
  EXPECT_NE(std::string(unset.status().message()).find("axis_point=(nan, nan, nan)"),
            std::string::npos);

  absl::StatusOr<AngleMeasurement> empty =
      MeasureHeapAngle(std::vector<SurfaceParticle>{}, HeapAt(Vec3::Zero()));
  ASSERT_FALSE(empty.ok());
  EXPECT_NE(std::string(empty.status().message()).find("particles: the input holds no particle"),
            std::string::npos);
  absl::StatusOr<AngleMeasurement> negative =
      MeasureHeapAngle(std::vector<SurfaceParticle>{{Vec3::Zero(), 0.001}, {Vec3::Zero(), -0.001}},
                       HeapAt(Vec3::Zero()));
  ASSERT_FALSE(negative.ok());
  EXPECT_NE(std::string(negative.status().message()).find("particles[1]: radius=-0.001"),
            std::string::npos)
      << negative.status().message();
  absl::StatusOr<AngleMeasurement> infinite = MeasureHeapAngle(
      std::vector<SurfaceParticle>{{Vec3(0, INFINITY, 0), 0.001}}, HeapAt(Vec3::Zero()));
  ASSERT_FALSE(infinite.ok());
  EXPECT_NE(std::string(infinite.status().message()).find("particles[0]: position=(0, inf, 0)"),
            std::string::npos)
      << infinite.status().message();
  absl::StatusOr<AngleMeasurement> points =
      MeasureHeapAngle(std::vector<SurfaceParticle>{{Vec3(0, 0, 1), 0.0}}, HeapAt(Vec3::Zero()));
  ASSERT_FALSE(points.ok());
  EXPECT_NE(std::string(points.status().message()).find("bin_width=0 must be > 0"),
            std::string::npos)
      << points.status().message();
}

// --- planar slope --------------------------------------------------------------------

TEST(SlopeAngle, SyntheticRampOfKnownAngleIsMeasuredWithinHalfADegree) {
  // Beds in the paper's shear box: 400 mm long, 300 mm between the side walls, from the
  // back wall down towards the opened flap.
  struct Case {
    double angle, top;
  };
  for (const Case r : {Case{30.0, 0.3}, Case{60.0, 0.4}}) {
    SCOPED_TRACE(r.angle);
    double sum = 0.0;
    for (int replicate = 0; replicate < kReplicates; ++replicate) {
      SCOPED_TRACE(replicate);
      const std::vector<SurfaceParticle> ramp =
          Ramp(r.angle, 0.4, 0.3, r.top, 100 * replicate + static_cast<uint64_t>(r.angle));
      absl::StatusOr<AngleMeasurement> m = MeasureSlopeAngle(ramp, ShearBox());
      ASSERT_TRUE(m.ok()) << m.status();
      Print(absl::StrFormat("ramp %.0f deg #%d, %d particles", r.angle, replicate, ramp.size()),
            r.angle, *m);
      EXPECT_TRUE(m->valid) << m->note;
      EXPECT_EQ(m->sectors_used, 5);
      ASSERT_EQ(m->fits.size(), 5u);
      EXPECT_NEAR(m->angle_deg, r.angle, kSingleBedTolDeg);
      EXPECT_LT(m->spread_deg, 2.0);  // five slices of 48 mm, about ten bins each
      EXPECT_GT(m->min_r_squared, 0.9);
      for (const LineFit& f : m->fits) EXPECT_LT(f.slope, 0.0);
      sum += m->angle_deg;
    }
    std::printf("[ measured ] ramp %.0f deg: mean of %d beds %.3f deg (error %+.3f)\n", r.angle,
                kReplicates, sum / kReplicates, sum / kReplicates - r.angle);
    EXPECT_NEAR(sum / kReplicates, r.angle, kTolDeg);
  }
}

TEST(SlopeAngle, SphereTopsNotCentresDefineTheSurface) {
  // As for the heap: graded sizes, fines high and 15 mm at the toe, each sphere touching
  // the plane from below.
  const double angle = 30.0;
  const std::vector<SurfaceParticle> layer = TouchingLayerOnRamp(angle, 0.4, 0.3, 0.3, 9);
  absl::StatusOr<AngleMeasurement> tops = MeasureSlopeAngle(layer, ShearBox());
  SlopeOptions by_centre = ShearBox();
  by_centre.bin_width = kLargestDiameter;
  by_centre.wall_margin = 2.0 * kLargestDiameter;
  absl::StatusOr<AngleMeasurement> centres = MeasureSlopeAngle(WithZeroRadius(layer), by_centre);
  ASSERT_TRUE(tops.ok()) << tops.status();
  ASSERT_TRUE(centres.ok()) << centres.status();
  Print("graded touching layer on a ramp, tops", angle, *tops);
  Print("graded touching layer on a ramp, centres (control)", angle, *centres);
  EXPECT_TRUE(tops->valid) << tops->note;
  EXPECT_NEAR(tops->angle_deg, angle, kTolDeg);
  EXPECT_GT(centres->angle_deg, angle + kTolDeg);
}

TEST(SlopeAngle, RampDescendingAlongAnyHorizontalDirectionIsMeasured) {
  const double angle = 40.0, turn = 120.0;
  const std::vector<SurfaceParticle> ramp = Ramp(angle, 0.4, 0.3, 0.35, 31, turn);
  SlopeOptions o = ShearBox();
  o.downhill = Vec3(std::cos(Rad(turn)), std::sin(Rad(turn)), 0.0) * 3.0;  // any length
  o.across = Vec3(-std::sin(Rad(turn)), std::cos(Rad(turn)), 0.0);
  absl::StatusOr<AngleMeasurement> m = MeasureSlopeAngle(ramp, o);
  ASSERT_TRUE(m.ok()) << m.status();
  Print("ramp 40 deg turned by 120 deg", angle, *m);
  EXPECT_TRUE(m->valid) << m->note;
  EXPECT_NEAR(m->angle_deg, angle, kSingleBedTolDeg);

  // The same bed unturned measures the same (up to rounding at bin edges).
  absl::StatusOr<AngleMeasurement> unturned =
      MeasureSlopeAngle(Ramp(angle, 0.4, 0.3, 0.35, 31), ShearBox());
  ASSERT_TRUE(unturned.ok()) << unturned.status();
  EXPECT_NEAR(m->angle_deg, unturned->angle_deg, 0.05);

  // Measured along the unturned axes, the region holds (almost) none of the turned bed.
  absl::StatusOr<AngleMeasurement> wrong = MeasureSlopeAngle(ramp, ShearBox());
  EXPECT_TRUE(!wrong.ok() || !wrong->valid);
}

TEST(SlopeAngle, FlatBedMeasuresNearlyZeroOverItsWholeHeight) {
  // A 60 mm layer between the side walls, longer than the part measured.
  const std::vector<SurfaceParticle> bed = FlatBed(-0.05, 0.45, 0.0, 0.3, 0.06, 12);
  SlopeOptions o = ShearBox();
  o.low_fraction = 0.0;
  o.high_fraction = 1.0;
  absl::StatusOr<AngleMeasurement> m = MeasureSlopeAngle(bed, o);
  ASSERT_TRUE(m.ok()) << m.status();
  Print("flat bed, slope measurement over [0, 1] of the height", 0.0, *m);
  EXPECT_TRUE(m->valid) << m->note;
  EXPECT_LT(m->angle_deg, kSingleBedTolDeg);
}

TEST(SlopeAngle, ParticlesNearTheSideWallsAreLeftOut) {
  // Raise the particles next to one side wall (wall friction holds a real bed up
  // there): within the default margin of two largest diameters they do not count.
  const double angle = 30.0;
  std::vector<SurfaceParticle> ramp = Ramp(angle, 0.4, 0.3, 0.3, 21);
  for (SurfaceParticle& p : ramp) {
    if (p.position.y() < 0.025) p.position.z() += 0.05 * (1.0 - p.position.x() / 0.4);
  }
  SlopeOptions o = ShearBox();
  o.slices = 1;
  absl::StatusOr<AngleMeasurement> m = MeasureSlopeAngle(ramp, o);
  ASSERT_TRUE(m.ok()) << m.status();
  Print("ramp 30 deg with a raised strip along a wall", angle, *m);
  EXPECT_NEAR(m->angle_deg, angle, kSingleBedTolDeg);
  EXPECT_EQ(m->spread_deg, 0.0);  // one slice
  ASSERT_EQ(m->fits.size(), 1u);

  o.wall_margin = 1e-6;  // now the strip counts and steepens the slope
  absl::StatusOr<AngleMeasurement> with_strip = MeasureSlopeAngle(ramp, o);
  ASSERT_TRUE(with_strip.ok()) << with_strip.status();
  Print("ramp 30 deg with a raised strip along a wall, no margin", angle, *with_strip);
  EXPECT_GT(with_strip->angle_deg, m->angle_deg + 2.0);
}

TEST(SlopeAngle, BadOptionsAreRefusedNamingTheField) {
  const std::vector<SurfaceParticle> ramp = Ramp(30.0, 0.4, 0.3, 0.3, 1);
  struct Case {
    std::function<void(SlopeOptions&)> change;
    std::string expected;
  };
  const std::vector<Case> cases = {
      {[](SlopeOptions& o) { o.slices = 0; }, "slope angle: slices=0 must be in [1, 1000]"},
      {[](SlopeOptions& o) { o.low_fraction = 0.9; },
       "low_fraction=0.9 must be < high_fraction=0.8"},
      {[](SlopeOptions& o) { o.high_fraction = 0; }, "high_fraction=0 must be in (0, 1]"},
      {[](SlopeOptions& o) { o.bin_width = INFINITY; }, "bin_width=inf must be finite and >= 0"},
      {[](SlopeOptions& o) { o.across_max = -1; }, "across_min=0 must be < across_max=-1"},
      {[](SlopeOptions& o) { o.across_min = NAN; },
       "across_min=nan and across_max=0.3 must be set"},
      {[](SlopeOptions& o) { o.along_min = 0.5; }, "along_min=0.5 must be < along_max=0.4"},
      {[](SlopeOptions& o) { o.along_max = NAN; }, "along_min=0 and along_max=nan must be set"},
      {[](SlopeOptions& o) { o.wall_margin = -0.01; }, "wall_margin=-0.01 must be finite and >= 0"},
      {[](SlopeOptions& o) { o.wall_margin = 0.15; },
       "wall_margin=0.15 m must be < half the width"},
      {[](SlopeOptions& o) { o.across_max = 0.05; },
       "wall_margin=0.03 m (two largest diameters) must be < half the width"},
      {[](SlopeOptions& o) { o.downhill = Vec3(1, 0, 1); },
       "downhill=(1, 0, 1) must be a finite, non-zero, horizontal vector"},
      {[](SlopeOptions& o) { o.across = Vec3::Zero(); },
       "across=(0, 0, 0) must be a finite, non-zero, horizontal vector"},
      {[](SlopeOptions& o) { o.across = Vec3(1, 1, 0); },
       "across=(1, 1, 0) must be perpendicular to downhill=(1, 0, 0)"},
      {[](SlopeOptions& o) {
         o.along_min = 5;
         o.along_max = 6;
       },
       "no particle lies in the measured region"},
      {[](SlopeOptions& o) { o.floor_z = 2; },
       "floor_z=2 must be below the highest particle top in the measured region"},
  };
  for (const Case& c : cases) {
    SlopeOptions o = ShearBox();
    c.change(o);
    absl::StatusOr<AngleMeasurement> m = MeasureSlopeAngle(ramp, o);
    ASSERT_FALSE(m.ok()) << c.expected;
    EXPECT_EQ(m.status().code(), absl::StatusCode::kInvalidArgument);
    EXPECT_NE(std::string(m.status().message()).find(c.expected), std::string::npos)
        << m.status().message() << "\n  expected: " << c.expected;
  }
  // The walls and the along extent are required: their defaults are refused.
  absl::StatusOr<AngleMeasurement> unset = MeasureSlopeAngle(ramp, SlopeOptions{});
  ASSERT_FALSE(unset.ok());
  EXPECT_NE(std::string(unset.status().message()).find("across_min=nan"), std::string::npos);
  EXPECT_FALSE(MeasureSlopeAngle(std::vector<SurfaceParticle>{}, ShearBox()).ok());
}

}  // namespace
}  // namespace dem
