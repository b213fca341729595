#include "dem/measure/angle_measurement.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "absl/status/status.h"
#include "absl/strings/str_format.h"

namespace dem {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kRadToDeg = 180.0 / kPi;

// One particle as a measurement sees it: the piece (sector or slice) it falls in, its
// bin in that piece, its horizontal coordinate along the direction of descent, and the
// height of its top.
struct Sample {
  int piece = 0;
  std::pair<int64_t, int64_t> bin;  // (index along the descent, index across it)
  double x = 0.0;
  double top = 0.0;
};

std::string VecText(const Vec3& v) { return absl::StrFormat("(%g, %g, %g)", v.x(), v.y(), v.z()); }

absl::Status Invalid(const char* where, const std::string& what) {
  return absl::InvalidArgumentError(absl::StrFormat("%s: %s", where, what));
}

// The checks both measurements share: particles, fractions, bin width, floor.
absl::Status CheckCommon(const char* where, const std::vector<SurfaceParticle>& particles,
                         double bin_width, double low_fraction, double high_fraction,
                         double floor_z, double* largest_radius) {
  if (particles.empty()) return Invalid(where, "particles: the input holds no particle");
  double largest = 0.0;
  for (size_t k = 0; k < particles.size(); ++k) {
    const SurfaceParticle& p = particles[k];
    if (!p.position.allFinite()) {
      return Invalid(where, absl::StrFormat("particles[%d]: position=%s must be finite", k,
                                            VecText(p.position)));
    }
    if (!(std::isfinite(p.radius) && p.radius >= 0.0)) {
      return Invalid(where, absl::StrFormat("particles[%d]: radius=%g must be finite and >= 0 m", k,
                                            p.radius));
    }
    largest = std::max(largest, p.radius);
  }
  if (!(low_fraction >= 0.0 && low_fraction < 1.0)) {
    return Invalid(where, absl::StrFormat("low_fraction=%g must be in [0, 1)", low_fraction));
  }
  if (!(high_fraction > 0.0 && high_fraction <= 1.0)) {
    return Invalid(where, absl::StrFormat("high_fraction=%g must be in (0, 1]", high_fraction));
  }
  if (!(low_fraction < high_fraction)) {
    return Invalid(where, absl::StrFormat("low_fraction=%g must be < high_fraction=%g",
                                          low_fraction, high_fraction));
  }
  if (!(std::isfinite(bin_width) && bin_width >= 0.0)) {
    return Invalid(where, absl::StrFormat("bin_width=%g must be finite and >= 0 m (0 = largest "
                                          "particle diameter)",
                                          bin_width));
  }
  if (bin_width == 0.0 && largest == 0.0) {
    return Invalid(where,
                   "bin_width=0 must be > 0 m when every particle radius is 0 (the default "
                   "is the largest particle diameter)");
  }
  if (!std::isfinite(floor_z)) {
    return Invalid(where, absl::StrFormat("floor_z=%g must be finite", floor_z));
  }
  *largest_radius = largest;
  return absl::OkStatus();
}

bool Fitted(const LineFit& fit) { return !std::isnan(fit.slope); }

LineFit NoFit(int points) {
  LineFit fit;
  fit.angle_deg = fit.slope = fit.intercept = fit.r_squared = kNaN;
  fit.points = points;
  return fit;
}

bool InBand(const LineFit& fit, double x, double band_low, double band_high) {
  const double surface = fit.intercept + fit.slope * x;
  return surface >= band_low && surface <= band_high;
}

// Least-squares line of top height against x, or a LineFit of NaNs with `points` set
// when fewer than 3 points (or no spread in x) allow none.
LineFit FitLine(const std::vector<Sample>& kept) {
  LineFit fit;
  fit.points = static_cast<int>(kept.size());
  double mean_x = 0.0, mean_y = 0.0;
  for (const Sample& s : kept) {
    mean_x += s.x;
    mean_y += s.top;
  }
  mean_x /= static_cast<double>(std::max<size_t>(kept.size(), 1));
  mean_y /= static_cast<double>(std::max<size_t>(kept.size(), 1));
  double sxx = 0.0, sxy = 0.0, syy = 0.0;
  for (const Sample& s : kept) {
    const double dx = s.x - mean_x, dy = s.top - mean_y;
    sxx += dx * dx;
    sxy += dx * dy;
    syy += dy * dy;
  }
  if (kept.size() < 3 || !(sxx > 0.0)) return NoFit(fit.points);
  fit.slope = sxy / sxx;
  fit.intercept = mean_y - fit.slope * mean_x;
  double ss_res = 0.0;
  for (const Sample& s : kept) {
    const double r = s.top - (fit.intercept + fit.slope * s.x);
    ss_res += r * r;
  }
  fit.r_squared = syy > 0.0 ? std::clamp(1.0 - ss_res / syy, 0.0, 1.0) : 1.0;
  fit.angle_deg = std::atan(std::abs(fit.slope)) * kRadToDeg;
  return fit;
}

// Highest top per bin, band selection, one line per piece, statistics.
//
// The band is applied to the surface, not to each bin's own top: a first fit uses the
// bins whose highest top lies in [band_low, band_high]; then the bins are chosen again
// by where they lie, those whose x puts that line in the band, and the line refitted
// once. Choosing points by their (rough) y would bias the slope flat: near the upper
// edge of the band it keeps the tops that happen to lie low, near the lower edge those
// that happen to lie high. Choosing them by x does not. (Repeating the second step
// until the choice settles can run away on a bed whose surface lies near an edge of
// the band, such as a flat bed measured over [0, 1]; once is enough.)
AngleMeasurement Fit(const std::vector<Sample>& samples, int pieces, double bin_width,
                     double band_low, double band_high, const char* piece_name) {
  // Per piece: bin -> the highest sample of that bin (the first one on a tie).
  std::vector<std::map<std::pair<int64_t, int64_t>, Sample>> highest(static_cast<size_t>(pieces));
  for (const Sample& s : samples) {
    auto [it, inserted] = highest[static_cast<size_t>(s.piece)].try_emplace(s.bin, s);
    if (!inserted && s.top > it->second.top) it->second = s;
  }

  AngleMeasurement m;
  m.fits.resize(static_cast<size_t>(pieces));
  std::vector<double> angles;
  double min_r2 = kNaN;
  for (int k = 0; k < pieces; ++k) {
    std::vector<Sample> kept;
    for (const auto& [bin, s] : highest[static_cast<size_t>(k)]) {
      if (s.top >= band_low && s.top <= band_high) kept.push_back(s);
    }
    LineFit fit = FitLine(kept);
    if (Fitted(fit)) {
      std::vector<Sample> by_position;
      for (const auto& [bin, s] : highest[static_cast<size_t>(k)]) {
        if (InBand(fit, s.x, band_low, band_high)) by_position.push_back(s);
      }
      fit = FitLine(by_position);
      // The refitted line itself must lie in the band at >= 3 of the bins it used:
      // else the first line came from stray low or high tops off the flank (a flat
      // bed's few deep tops, say) and the flank is not in the band at all.
      int confirmed = 0;
      for (const Sample& s : by_position) confirmed += InBand(fit, s.x, band_low, band_high);
      if (Fitted(fit) && confirmed < 3) fit = NoFit(confirmed);
    }
    m.fits[static_cast<size_t>(k)] = fit;
    if (!Fitted(fit)) continue;
    angles.push_back(fit.angle_deg);
    min_r2 = std::isnan(min_r2) ? fit.r_squared : std::min(min_r2, fit.r_squared);
  }

  const int used = static_cast<int>(angles.size());
  m.sectors_used = used;
  m.min_r_squared = min_r2;
  if (used == 0) {
    m.angle_deg = kNaN;
    m.spread_deg = 0.0;
  } else {
    double mean = 0.0;
    for (double a : angles) mean += a;
    mean /= used;
    double var = 0.0;
    for (double a : angles) var += (a - mean) * (a - mean);
    m.angle_deg = mean;
    m.spread_deg = used > 1 ? std::sqrt(var / (used - 1)) : 0.0;
  }
  const int needed = (pieces + 1) / 2;
  m.valid = used >= needed;
  if (!m.valid) {
    m.note = absl::StrFormat(
        "%d of %d %ss gave a fit (>= 3 bins of %g m where the surface lies in [%g, %g] m, "
        "between low_fraction and high_fraction of the height); at least %d needed",
        used, pieces, piece_name, bin_width, band_low, band_high, needed);
  }
  return m;
}

std::vector<SurfaceParticle> FromStore(const ParticleStore& store) {
  std::vector<SurfaceParticle> out(store.size());
  for (size_t k = 0; k < store.size(); ++k) out[k] = {store.position[k], store.radius[k]};
  return out;
}

// Unit horizontal vector of `v`, or an error naming `field`.
absl::StatusOr<Vec3> HorizontalUnit(const char* where, const char* field, const Vec3& v) {
  const double norm = v.norm();
  if (!(v.allFinite() && norm > 0.0 && std::abs(v.z()) <= 1e-6 * norm)) {
    return Invalid(where, absl::StrFormat("%s=%s must be a finite, non-zero, horizontal "
                                          "vector (z = 0)",
                                          field, VecText(v)));
  }
  return Vec3(v.x() / norm, v.y() / norm, 0.0);
}

}  // namespace

absl::StatusOr<AngleMeasurement> MeasureHeapAngle(const std::vector<SurfaceParticle>& particles,
                                                  const HeapOptions& o) {
  constexpr const char* kWhere = "heap angle";
  double largest_radius = 0.0;
  if (absl::Status s = CheckCommon(kWhere, particles, o.bin_width, o.low_fraction, o.high_fraction,
                                   o.floor_z, &largest_radius);
      !s.ok()) {
    return s;
  }
  if (!(std::isfinite(o.axis_point.x()) && std::isfinite(o.axis_point.y()))) {
    return Invalid(kWhere, absl::StrFormat("axis_point=%s must have finite x and y (the heap "
                                           "axis is vertical through it)",
                                           VecText(o.axis_point)));
  }
  if (o.sectors < 1 || o.sectors > 360) {
    return Invalid(kWhere, absl::StrFormat("sectors=%d must be in [1, 360]", o.sectors));
  }
  if (!(std::isfinite(o.max_radius) && o.max_radius >= 0.0)) {
    return Invalid(kWhere, absl::StrFormat("max_radius=%g must be finite and >= 0 m (0 = no "
                                           "limit)",
                                           o.max_radius));
  }
  const double bin_width = o.bin_width > 0.0 ? o.bin_width : 2.0 * largest_radius;
  const double sector_angle = 2.0 * kPi / o.sectors;

  // Bins are cells of equal area, one bin width squared. Ring j holds the particles
  // [j, j + 1) bin widths from the axis; within a sector it is cut, from the sector's
  // first edge, into cells of 1 / (j + 1/2) rad (one bin width wide at mid-ring); the
  // sliver left at the far edge, a ring too narrow for one cell (near the axis), and a
  // ring cut by max_radius are not used. Equal areas matter: the highest top of a bin
  // lies closer to the surface the more surface particles the bin holds, so bins that
  // grew with the distance from the axis (whole rings of a sector, wedges) would
  // flatten the line, and a part-bin at max_radius would drop its end.
  std::vector<Sample> samples;
  samples.reserve(particles.size());
  double highest_top = -std::numeric_limits<double>::infinity();
  size_t around_axis = 0;
  for (const SurfaceParticle& p : particles) {
    const double dx = p.position.x() - o.axis_point.x();
    const double dy = p.position.y() - o.axis_point.y();
    const double rho = std::hypot(dx, dy);
    if (o.max_radius > 0.0 && rho > o.max_radius) continue;
    ++around_axis;
    const double top = p.position.z() + p.radius;
    highest_top = std::max(highest_top, top);
    const auto ring = static_cast<int64_t>(std::floor(rho / bin_width));
    if (o.max_radius > 0.0 && static_cast<double>(ring + 1) * bin_width > o.max_radius) continue;
    const double mid = static_cast<double>(ring) + 0.5;  // mid-ring radius in bin widths
    const auto cells = static_cast<int64_t>(std::floor(sector_angle * mid));
    if (cells < 1) continue;
    double phi = std::atan2(dy, dx);
    if (phi < 0.0) phi += 2.0 * kPi;
    const int sector = std::min(static_cast<int>(phi / sector_angle), o.sectors - 1);
    const double across = phi - sector * sector_angle;  // rad from the sector's first edge
    const auto cell = static_cast<int64_t>(across * mid);
    if (cell >= cells) continue;
    samples.push_back({sector, {ring, cell}, rho, top});
  }
  if (around_axis == 0) {
    return Invalid(kWhere, absl::StrFormat("max_radius=%g m leaves no particle around the "
                                           "axis through %s",
                                           o.max_radius, VecText(o.axis_point)));
  }
  const double height = highest_top - o.floor_z;
  if (!(height > 0.0)) {
    return Invalid(kWhere, absl::StrFormat("floor_z=%g must be below the highest particle "
                                           "top, %g m",
                                           o.floor_z, highest_top));
  }
  return Fit(samples, o.sectors, bin_width, o.floor_z + o.low_fraction * height,
             o.floor_z + o.high_fraction * height, "sector");
}

absl::StatusOr<AngleMeasurement> MeasureHeapAngle(const ParticleStore& particles,
                                                  const HeapOptions& options) {
  return MeasureHeapAngle(FromStore(particles), options);
}

absl::StatusOr<AngleMeasurement> MeasureSlopeAngle(const std::vector<SurfaceParticle>& particles,
                                                   const SlopeOptions& o) {
  constexpr const char* kWhere = "slope angle";
  double largest_radius = 0.0;
  if (absl::Status s = CheckCommon(kWhere, particles, o.bin_width, o.low_fraction, o.high_fraction,
                                   o.floor_z, &largest_radius);
      !s.ok()) {
    return s;
  }
  absl::StatusOr<Vec3> downhill = HorizontalUnit(kWhere, "downhill", o.downhill);
  if (!downhill.ok()) return downhill.status();
  absl::StatusOr<Vec3> across = HorizontalUnit(kWhere, "across", o.across);
  if (!across.ok()) return across.status();
  if (std::abs(downhill->dot(*across)) > 1e-6) {
    return Invalid(kWhere, absl::StrFormat("across=%s must be perpendicular to downhill=%s",
                                           VecText(o.across), VecText(o.downhill)));
  }
  if (!(std::isfinite(o.across_min) && std::isfinite(o.across_max))) {
    return Invalid(kWhere, absl::StrFormat("across_min=%g and across_max=%g must be set to the "
                                           "side walls (finite, m)",
                                           o.across_min, o.across_max));
  }
  if (!(o.across_min < o.across_max)) {
    return Invalid(kWhere, absl::StrFormat("across_min=%g must be < across_max=%g", o.across_min,
                                           o.across_max));
  }
  if (!(std::isfinite(o.along_min) && std::isfinite(o.along_max))) {
    return Invalid(kWhere, absl::StrFormat("along_min=%g and along_max=%g must be set to the "
                                           "extent of the slope (finite, m)",
                                           o.along_min, o.along_max));
  }
  if (!(o.along_min < o.along_max)) {
    return Invalid(
        kWhere, absl::StrFormat("along_min=%g must be < along_max=%g", o.along_min, o.along_max));
  }
  if (!(std::isfinite(o.wall_margin) && o.wall_margin >= 0.0)) {
    return Invalid(kWhere, absl::StrFormat("wall_margin=%g must be finite and >= 0 m (0 = two "
                                           "largest diameters)",
                                           o.wall_margin));
  }
  if (o.slices < 1 || o.slices > 1000) {
    return Invalid(kWhere, absl::StrFormat("slices=%d must be in [1, 1000]", o.slices));
  }
  const double margin = o.wall_margin > 0.0 ? o.wall_margin : 4.0 * largest_radius;
  const double lo = o.across_min + margin, hi = o.across_max - margin;
  if (!(lo < hi)) {
    return Invalid(kWhere,
                   absl::StrFormat("wall_margin=%g m%s must be < half the width "
                                   "between across_min=%g and across_max=%g",
                                   margin, o.wall_margin > 0.0 ? "" : " (two largest diameters)",
                                   o.across_min, o.across_max));
  }
  const double bin_width = o.bin_width > 0.0 ? o.bin_width : 2.0 * largest_radius;
  const double slice_width = (hi - lo) / o.slices;

  std::vector<Sample> samples;
  samples.reserve(particles.size());
  double highest_top = -std::numeric_limits<double>::infinity();
  size_t in_region = 0;
  for (const SurfaceParticle& p : particles) {
    const double t = p.position.dot(*across);
    const double s = p.position.dot(*downhill);
    if (t < lo || t > hi || s < o.along_min || s > o.along_max) continue;
    ++in_region;
    const double top = p.position.z() + p.radius;
    highest_top = std::max(highest_top, top);
    const int slice = std::min(static_cast<int>((t - lo) / slice_width), o.slices - 1);
    // Bins of one bin width from along_min; a part-bin at along_max is not used.
    const auto bin = static_cast<int64_t>(std::floor((s - o.along_min) / bin_width));
    if (o.along_min + static_cast<double>(bin + 1) * bin_width > o.along_max) continue;
    samples.push_back({slice, {bin, 0}, s, top});
  }
  if (in_region == 0) {
    return Invalid(kWhere, absl::StrFormat("no particle lies in the measured region (across "
                                           "[%g, %g] m after wall_margin, along [%g, %g] m)",
                                           lo, hi, o.along_min, o.along_max));
  }
  const double height = highest_top - o.floor_z;
  if (!(height > 0.0)) {
    return Invalid(kWhere, absl::StrFormat("floor_z=%g must be below the highest particle "
                                           "top in the measured region, %g m",
                                           o.floor_z, highest_top));
  }
  return Fit(samples, o.slices, bin_width, o.floor_z + o.low_fraction * height,
             o.floor_z + o.high_fraction * height, "slice");
}

absl::StatusOr<AngleMeasurement> MeasureSlopeAngle(const ParticleStore& particles,
                                                   const SlopeOptions& options) {
  return MeasureSlopeAngle(FromStore(particles), options);
}

}  // namespace dem
