#pragma once
// Angle of a settled granular surface: the repose angle of a heap (lifting cylinder,
// draw-down lower box) and the angle of a planar slope between side walls (shear box,
// draw-down upper box). Method of PHYSICS.md "Calibration tests and their angles";
// docs/angle-measurement.md explains it, its options and its limits.
//
// Both measurements cut the bed into pieces (angular sectors about the heap axis, or
// slices across the slope), bin each piece by one largest particle diameter along the
// direction of descent, keep the highest particle top (z + radius) of every bin, and
// fit top height against that particle's own horizontal coordinate (distance from the
// axis, or coordinate along `downhill`) by least squares, over the bins where the
// surface lies between low_fraction and high_fraction of the bed height above floor_z.
// The angle of a piece is atan(|slope|). Three refinements of PHYSICS.md's wording,
// each removing a bias that the tests measure (docs/angle-measurement.md):
//  * heap bins are cells of equal area (one bin width squared), not whole rings of a
//    sector, and cells too narrow near the axis or cut by max_radius are not used; a
//    part-bin at along_max is not used either;
//  * the band is applied to the surface, not to each bin's own top: a first line
//    through the bins whose top is in the band chooses the bins whose position puts
//    the line in the band, and the line is refitted through those once;
//  * a fit counts only if the refitted line lies in the band at >= 3 of its bins.
#include <limits>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "dem/particles.h"
#include "dem/vec.h"

namespace dem {

struct SurfaceParticle {
  Vec3 position = Vec3::Zero();  // centre, m
  double radius = 0.0;           // m, >= 0
};

struct LineFit {
  double angle_deg = 0.0;  // atan(|slope|), degrees; NaN when the piece gave no fit
  double slope = 0.0;      // d(top height)/d(horizontal coordinate); < 0 for a heap or a
                           // slope descending along `downhill`; NaN when no fit
  double intercept = 0.0;  // top height at horizontal coordinate 0, m; NaN when no fit
  double r_squared = 0.0;  // coefficient of determination; 1 when the tops are all equal
  int points = 0;          // bins that entered the fit; a fit needs >= 3 (when there is
                           // no fit: the bins that were available)
};

struct AngleMeasurement {
  double angle_deg = 0.0;      // mean over the sectors / slices that gave a fit (NaN if none)
  double spread_deg = 0.0;     // their sample standard deviation (0 if only one)
  double min_r_squared = 0.0;  // worst R^2 among them (NaN if none)
  std::vector<LineFit> fits;   // one per sector or slice, in order (see below)
  int sectors_used = 0;        // sectors / slices that gave a fit
  bool valid = false;          // at least half of them gave a fit with >= 3 points
  std::string note;            // why invalid, or empty
};
// Sector k covers azimuths [k, k+1) * 360/sectors degrees, counted anticlockwise (seen
// from above) from +x about the heap axis. Slice k covers the k-th equal part of
// [across_min + wall_margin, across_max - wall_margin], from across_min upwards.

struct HeapOptions {
  // The heap axis is the vertical (z) line through this point; only x and y are used.
  // Required: the default (NaN) is refused.
  Vec3 axis_point = Vec3::Constant(std::numeric_limits<double>::quiet_NaN());
  int sectors = 8;            // [1, 360]
  double bin_width = 0.0;     // radial bin width, m; 0 = largest particle diameter
  double low_fraction = 0.2;  // keep bins whose top lies in [low, high] x heap height
  double high_fraction = 0.8;
  double floor_z = 0.0;     // base of the heap; heap height = highest top - floor_z
  double max_radius = 0.0;  // ignore particles farther from the axis, m; 0 = no limit
};

// Repose angle of a heap. Errors (InvalidArgument) for bad options, an empty input,
// a non-finite or negative-radius particle, or no particle top above floor_z.
absl::StatusOr<AngleMeasurement> MeasureHeapAngle(const std::vector<SurfaceParticle>& particles,
                                                  const HeapOptions& options);
absl::StatusOr<AngleMeasurement> MeasureHeapAngle(const ParticleStore& particles,
                                                  const HeapOptions& options);

struct SlopeOptions {
  // Horizontal direction along which the surface descends, and the horizontal
  // direction across the slope (perpendicular to it). Neither needs unit length.
  // Coordinates along them are p . unit(direction), measured from the world origin.
  Vec3 downhill = Vec3::UnitX();
  Vec3 across = Vec3::UnitY();
  // Side walls (across coordinates), m. Required: the default (NaN) is refused.
  double across_min = std::numeric_limits<double>::quiet_NaN();
  double across_max = std::numeric_limits<double>::quiet_NaN();
  double wall_margin = 0.0;  // m kept clear of each side wall; 0 = two largest diameters
  int slices = 5;            // [1, 1000]
  double bin_width = 0.0;    // bin width along downhill, m; 0 = largest particle diameter
  double low_fraction = 0.2;
  double high_fraction = 0.8;
  double floor_z = 0.0;  // bed height = highest top in the measured region - floor_z
  // Extent of the slope region along downhill (along coordinates), m. Required.
  double along_min = std::numeric_limits<double>::quiet_NaN();
  double along_max = std::numeric_limits<double>::quiet_NaN();
};

// Angle of a planar slope. Errors as MeasureHeapAngle, and also when the walls,
// margins and along extent leave no region or it holds no particle.
absl::StatusOr<AngleMeasurement> MeasureSlopeAngle(const std::vector<SurfaceParticle>& particles,
                                                   const SlopeOptions& options);
absl::StatusOr<AngleMeasurement> MeasureSlopeAngle(const ParticleStore& particles,
                                                   const SlopeOptions& options);

}  // namespace dem
