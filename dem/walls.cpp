#include "dem/walls.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>

#include "absl/strings/str_format.h"

namespace dem {

namespace {

// The single-leg trapezoidal (or, when too short to cruise, triangular) profile.
struct LegProfile {
  double peak, t_up, t_cruise, t_down, cruise_distance;
};

LegProfile Profile(const Motion& m) {
  LegProfile p;
  const double v = m.speed;
  p.t_up = m.acceleration > 0.0 ? v / m.acceleration : 0.0;
  p.t_down = m.deceleration > 0.0 ? v / m.deceleration : 0.0;
  p.peak = v;
  p.cruise_distance = m.distance - 0.5 * v * p.t_up - 0.5 * v * p.t_down;
  if (p.cruise_distance < 0.0) {
    const double a = m.acceleration > 0.0 ? m.acceleration : 1e300;
    const double d = m.deceleration > 0.0 ? m.deceleration : 1e300;
    p.peak = std::sqrt(2.0 * m.distance * a * d / (a + d));
    p.t_up = p.peak / a;
    p.t_down = p.peak / d;
    p.cruise_distance = 0.0;
  }
  p.t_cruise = p.peak > 0.0 ? p.cruise_distance / p.peak : 0.0;
  return p;
}

double LegProgress(const Motion& m, const LegProfile& p, double tau) {
  if (tau <= 0.0) return 0.0;
  if (tau < p.t_up) return 0.5 * p.peak / p.t_up * tau * tau;
  const double s_up = 0.5 * p.peak * p.t_up;
  if (tau < p.t_up + p.t_cruise || !std::isfinite(m.distance))
    return s_up + p.peak * (tau - p.t_up);
  const double into_down = std::min(tau - p.t_up - p.t_cruise, p.t_down);
  const double s = s_up + p.cruise_distance + p.peak * into_down -
                   (p.t_down > 0.0 ? 0.5 * p.peak / p.t_down * into_down * into_down : 0.0);
  return std::min(s, m.distance);
}

}  // namespace

double Motion::LegDuration() const {
  if (!std::isfinite(distance)) return std::numeric_limits<double>::infinity();
  const LegProfile p = Profile(*this);
  return p.t_up + p.t_cruise + p.t_down;
}

double Motion::Progress(double t) const {
  if (kind == Kind::kNone || t <= start_time) return 0.0;
  const double tau = t - start_time;
  if (kind == Kind::kRotation) return std::min(angular_speed * tau, angle);
  const LegProfile profile = Profile(*this);
  if (passes <= 1 || !std::isfinite(distance)) return LegProgress(*this, profile, tau);
  const double period = profile.t_up + profile.t_cruise + profile.t_down + dwell;
  const double leg = std::floor(tau / period);
  if (leg >= passes) return passes % 2 == 1 ? distance : 0.0;
  const double s = LegProgress(*this, profile, tau - leg * period);
  return static_cast<int64_t>(leg) % 2 == 0 ? s : distance - s;
}

double Motion::Rate(double t) const {
  if (kind == Kind::kNone || t <= start_time) return 0.0;
  // Central difference of the exact progress: the profile is piecewise quadratic.
  const double h = 1e-7;
  return (Progress(t + h) - Progress(std::max(t - h, start_time))) /
         (t + h - std::max(t - h, start_time));
}

void Wall::MoveTo(double t) {
  if (kind == Kind::kPlane || motion.kind == Motion::Kind::kNone) return;
  const double progress = motion.Progress(t);
  const double rate = motion.Rate(t);
  if (motion.kind == Motion::Kind::kTranslation) {
    const Vec3 offset = progress * motion.direction;
    for (size_t k = 0; k < vertices.size(); ++k) vertices[k] = reference_vertices[k] + offset;
    linear_velocity = rate * motion.direction;
    angular_velocity.setZero();
  } else {
    const Eigen::AngleAxisd rotation(progress, motion.axis_direction);
    const Eigen::Matrix3d r = rotation.toRotationMatrix();
    for (size_t k = 0; k < vertices.size(); ++k) {
      vertices[k] = motion.axis_point + r * (reference_vertices[k] - motion.axis_point);
    }
    linear_velocity.setZero();
    angular_velocity = rate * motion.axis_direction;
    rotation_centre = motion.axis_point;
  }
}

Wall MakePlane(std::string name, const Vec3& point, const Vec3& normal, int material) {
  Wall w;
  w.name = std::move(name);
  w.kind = Wall::Kind::kPlane;
  w.material = material;
  w.plane_point = point;
  w.plane_normal = normal.normalized();
  return w;
}

namespace {
void AddRectangle(Wall& w, const Vec3& origin, const Vec3& u, const Vec3& v, int n_u, int n_v) {
  const uint32_t base = static_cast<uint32_t>(w.reference_vertices.size());
  for (int j = 0; j <= n_v; ++j) {
    for (int i = 0; i <= n_u; ++i) {
      w.reference_vertices.push_back(origin + u * (double(i) / n_u) + v * (double(j) / n_v));
    }
  }
  const auto at = [&](int i, int j) { return base + static_cast<uint32_t>(j * (n_u + 1) + i); };
  for (int j = 0; j < n_v; ++j) {
    for (int i = 0; i < n_u; ++i) {
      w.triangles.push_back({at(i, j), at(i + 1, j), at(i + 1, j + 1)});
      w.triangles.push_back({at(i, j), at(i + 1, j + 1), at(i, j + 1)});
    }
  }
}

// Merges vertices closer than `tolerance` so that triangles share edges and vertices.
void WeldVertices(Wall& w, double tolerance) {
  std::map<std::array<long long, 3>, uint32_t> index;
  std::vector<Vec3> welded;
  std::vector<uint32_t> remap(w.reference_vertices.size());
  for (size_t k = 0; k < w.reference_vertices.size(); ++k) {
    const Vec3& p = w.reference_vertices[k];
    const std::array<long long, 3> key = {std::llround(p.x() / tolerance),
                                          std::llround(p.y() / tolerance),
                                          std::llround(p.z() / tolerance)};
    auto [it, inserted] = index.emplace(key, static_cast<uint32_t>(welded.size()));
    if (inserted) welded.push_back(p);
    remap[k] = it->second;
  }
  for (auto& t : w.triangles) {
    for (uint32_t& v : t) v = remap[v];
  }
  w.triangles.erase(
      std::remove_if(w.triangles.begin(), w.triangles.end(),
                     [](const auto& t) { return t[0] == t[1] || t[1] == t[2] || t[0] == t[2]; }),
      w.triangles.end());
  w.reference_vertices = std::move(welded);
}

Wall FinishMesh(Wall w) {
  WeldVertices(w, 1e-9);
  w.vertices = w.reference_vertices;
  return w;
}
}  // namespace

Wall MakeRectangle(std::string name, const Vec3& origin, const Vec3& u, const Vec3& v, int material,
                   int n_u, int n_v) {
  Wall w;
  w.name = std::move(name);
  w.material = material;
  AddRectangle(w, origin, u, v, n_u, n_v);
  return FinishMesh(std::move(w));
}

void AppendMesh(Wall& into, const Wall& part) {
  into.kind = Wall::Kind::kMesh;
  const std::string& piece = part.name.empty() ? into.name : part.name;
  const size_t before = into.triangles.size();
  if (into.part_names.empty() && piece != into.name) {
    // Until now every triangle was the wall's own.
    if (before > 0) into.part_names.push_back(into.name);
    into.triangle_part.assign(before, 0);
  }
  if (!into.part_names.empty() || piece != into.name) {
    auto found = std::find(into.part_names.begin(), into.part_names.end(), piece);
    if (found == into.part_names.end()) found = into.part_names.insert(found, piece);
    into.triangle_part.insert(into.triangle_part.end(), part.triangles.size(),
                              static_cast<uint16_t>(found - into.part_names.begin()));
  }
  const auto base = static_cast<uint32_t>(into.reference_vertices.size());
  into.reference_vertices.insert(into.reference_vertices.end(), part.reference_vertices.begin(),
                                 part.reference_vertices.end());
  for (const auto& t : part.triangles)
    into.triangles.push_back({t[0] + base, t[1] + base, t[2] + base});
  into.vertices = into.reference_vertices;
}

Wall MakeBox(std::string name, const Vec3& min, const Vec3& max, int material, bool open_top) {
  Wall w;
  w.name = std::move(name);
  w.material = material;
  const Vec3 d = max - min;
  const Vec3 ex(d.x(), 0, 0), ey(0, d.y(), 0), ez(0, 0, d.z());
  AddRectangle(w, min, ex, ey, 1, 1);                      // floor
  if (!open_top) AddRectangle(w, min + ez, ex, ey, 1, 1);  // lid
  AddRectangle(w, min, ey, ez, 1, 1);                      // x = min
  AddRectangle(w, min + ex, ey, ez, 1, 1);                 // x = max
  AddRectangle(w, min, ex, ez, 1, 1);                      // y = min
  AddRectangle(w, min + ey, ex, ez, 1, 1);                 // y = max
  return FinishMesh(std::move(w));
}

Wall MakeCylinder(std::string name, const Vec3& base_centre, double radius, double height,
                  int segments, int material) {
  Wall w;
  w.name = std::move(name);
  w.material = material;
  for (int k = 0; k < segments; ++k) {
    const double a = 2.0 * kPi * k / segments;
    const double b = 2.0 * kPi * (k + 1) / segments;
    const Vec3 p(radius * std::cos(a), radius * std::sin(a), 0.0);
    const Vec3 q(radius * std::cos(b), radius * std::sin(b), 0.0);
    AddRectangle(w, base_centre + p, q - p, Vec3(0, 0, height), 1, 1);
  }
  return FinishMesh(std::move(w));
}

absl::StatusOr<Wall> LoadStl(const std::string& path, std::string name, int material,
                             double scale) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return absl::NotFoundError(absl::StrFormat("stl: cannot open '%s'", path));
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  Wall w;
  w.name = std::move(name);
  w.material = material;
  auto add_triangle = [&](const Vec3& a, const Vec3& b, const Vec3& c) {
    const uint32_t base = static_cast<uint32_t>(w.reference_vertices.size());
    w.reference_vertices.push_back(a * scale);
    w.reference_vertices.push_back(b * scale);
    w.reference_vertices.push_back(c * scale);
    w.triangles.push_back({base, base + 1, base + 2});
  };
  const bool looks_ascii = bytes.rfind("solid", 0) == 0 && bytes.find("facet") != std::string::npos;
  if (looks_ascii) {
    std::istringstream text(bytes);
    std::string word;
    std::vector<Vec3> corners;
    while (text >> word) {
      if (word != "vertex") continue;
      Vec3 p;
      if (!(text >> p.x() >> p.y() >> p.z())) {
        return absl::InvalidArgumentError(
            absl::StrFormat("stl: '%s': malformed vertex line", path));
      }
      corners.push_back(p);
      if (corners.size() == 3) {
        add_triangle(corners[0], corners[1], corners[2]);
        corners.clear();
      }
    }
  } else {
    if (bytes.size() < 84) {
      return absl::InvalidArgumentError(
          absl::StrFormat("stl: '%s': %d bytes, too short for binary STL", path, bytes.size()));
    }
    uint32_t count = 0;
    std::memcpy(&count, bytes.data() + 80, 4);
    if (bytes.size() < 84 + size_t{count} * 50) {
      return absl::InvalidArgumentError(absl::StrFormat(
          "stl: '%s': header says %d triangles, file holds %d bytes", path, count, bytes.size()));
    }
    for (uint32_t t = 0; t < count; ++t) {
      const char* rec = bytes.data() + 84 + size_t{t} * 50 + 12;
      Vec3 c[3];
      for (int v = 0; v < 3; ++v) {
        float xyz[3];
        std::memcpy(xyz, rec + 12 * v, 12);
        c[v] = Vec3(xyz[0], xyz[1], xyz[2]);
      }
      add_triangle(c[0], c[1], c[2]);
    }
  }
  if (w.triangles.empty()) {
    return absl::InvalidArgumentError(absl::StrFormat("stl: '%s' holds no triangles", path));
  }
  return FinishMesh(std::move(w));
}

ClosestPoint ClosestPointOnTriangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0.0 && d2 <= 0.0) return {a, Feature::kVertex};
  const Vec3 bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0.0 && d4 <= d3) return {b, Feature::kVertex};
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0) return {a + d1 / (d1 - d3) * ab, Feature::kEdge};
  const Vec3 cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0.0 && d5 <= d6) return {c, Feature::kVertex};
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0) return {a + d2 / (d2 - d6) * ac, Feature::kEdge};
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0) {
    return {b + (d4 - d3) / ((d4 - d3) + (d5 - d6)) * (c - b), Feature::kEdge};
  }
  const double denom = 1.0 / (va + vb + vc);
  return {a + ab * (vb * denom) + ac * (vc * denom), Feature::kFace};
}

}  // namespace dem
