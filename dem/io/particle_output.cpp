#include "dem/io/particle_output.h"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <numeric>
#include <vector>

#include "absl/strings/str_format.h"
#include "fmt/format.h"

namespace dem {
namespace {

// Storage indices of the particles in increasing persistent id.
std::vector<uint32_t> OrderById(const ParticleStore& p) {
  std::vector<uint32_t> order(p.size());
  std::iota(order.begin(), order.end(), 0u);
  std::sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) { return p.id[a] < p.id[b]; });
  return order;
}

using Buffer = fmt::memory_buffer;

void AppendDataArrayHeader(Buffer& out, const char* type, const char* name, int components) {
  if (components > 1) {
    fmt::format_to(std::back_inserter(out),
                   "        <DataArray type=\"{}\" Name=\"{}\" NumberOfComponents=\"{}\" "
                   "format=\"ascii\">\n",
                   type, name, components);
  } else {
    fmt::format_to(std::back_inserter(out),
                   "        <DataArray type=\"{}\" Name=\"{}\" format=\"ascii\">\n", type, name);
  }
}

void AppendDataArrayFooter(Buffer& out) {
  fmt::format_to(std::back_inserter(out), "        </DataArray>\n");
}

// Writes `count` values produced by `value(k)` (already formatted), several per line.
template <typename Value>
void AppendValues(Buffer& out, size_t count, Value value) {
  for (size_t k = 0; k < count; ++k) {
    fmt::format_to(std::back_inserter(out), "{}{}", k % 8 == 0 ? "          " : " ", value(k));
    if (k % 8 == 7 || k + 1 == count) fmt::format_to(std::back_inserter(out), "\n");
  }
}

std::string Vec3Text(const Vec3& v) { return fmt::format("{} {} {}", v.x(), v.y(), v.z()); }

void AppendVtuHead(Buffer& out, size_t points, size_t cells) {
  fmt::format_to(std::back_inserter(out),
                 "<?xml version=\"1.0\"?>\n"
                 "<VTKFile type=\"UnstructuredGrid\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
                 "  <UnstructuredGrid>\n"
                 "    <Piece NumberOfPoints=\"{}\" NumberOfCells=\"{}\">\n",
                 points, cells);
}

void AppendVtuTail(Buffer& out) {
  fmt::format_to(std::back_inserter(out),
                 "    </Piece>\n"
                 "  </UnstructuredGrid>\n"
                 "</VTKFile>\n");
}

}  // namespace

absl::Status WriteFileAtomically(const std::string& path, const std::string& contents) {
  static std::atomic<uint64_t> counter{0};
  const std::string temp =
      absl::StrFormat("%s.tmp.%d.%d", path, static_cast<int>(::getpid()), counter++);
  std::FILE* f = std::fopen(temp.c_str(), "wb");
  if (f == nullptr) {
    return absl::UnavailableError(
        absl::StrFormat("cannot create '%s': %s", temp, std::strerror(errno)));
  }
  const size_t written = std::fwrite(contents.data(), 1, contents.size(), f);
  const bool write_failed = written != contents.size() || std::fflush(f) != 0;
  const int write_errno = errno;
  const bool close_failed = std::fclose(f) != 0;
  if (write_failed || close_failed) {
    std::error_code ignored;
    std::filesystem::remove(temp, ignored);
    return absl::UnavailableError(absl::StrFormat("cannot write '%s': %s", temp,
                                                  std::strerror(write_failed ? write_errno : errno)));
  }
  std::error_code ec;
  std::filesystem::rename(temp, path, ec);
  if (ec) {
    std::error_code ignored;
    std::filesystem::remove(temp, ignored);
    return absl::UnavailableError(
        absl::StrFormat("cannot rename '%s' to '%s': %s", temp, path, ec.message()));
  }
  return absl::OkStatus();
}

absl::Status WriteParticlesCsv(const Simulation& sim, const std::string& path) {
  const ParticleStore& p = sim.particles();
  Buffer out;
  fmt::format_to(std::back_inserter(out),
                 "id,size_group,material,radius_m,x_m,y_m,z_m,vx_m_s,vy_m_s,vz_m_s,wx_rad_s,"
                 "wy_rad_s,wz_rad_s\n");
  for (uint32_t k : OrderById(p)) {
    const Vec3& x = p.position[k];
    const Vec3& v = p.velocity[k];
    const Vec3& w = p.angular_velocity[k];
    fmt::format_to(std::back_inserter(out), "{},{},{},{},{},{},{},{},{},{},{},{},{}\n", p.id[k],
                   int{p.size_group[k]}, int{p.material[k]}, p.radius[k], x.x(), x.y(), x.z(),
                   v.x(), v.y(), v.z(), w.x(), w.y(), w.z());
  }
  return WriteFileAtomically(path, fmt::to_string(out));
}

absl::Status WriteParticlesVtu(const Simulation& sim, const std::string& path) {
  const ParticleStore& p = sim.particles();
  const std::vector<uint32_t> order = OrderById(p);
  const size_t n = order.size();
  Buffer out;
  AppendVtuHead(out, n, n);
  fmt::format_to(std::back_inserter(out),
                 "      <PointData Scalars=\"size_group\" Vectors=\"velocity\">\n");
  AppendDataArrayHeader(out, "UInt32", "id", 1);
  AppendValues(out, n, [&](size_t k) { return fmt::format("{}", p.id[order[k]]); });
  AppendDataArrayFooter(out);
  AppendDataArrayHeader(out, "Int32", "size_group", 1);
  AppendValues(out, n, [&](size_t k) { return fmt::format("{}", int{p.size_group[order[k]]}); });
  AppendDataArrayFooter(out);
  AppendDataArrayHeader(out, "Int32", "material", 1);
  AppendValues(out, n, [&](size_t k) { return fmt::format("{}", int{p.material[order[k]]}); });
  AppendDataArrayFooter(out);
  AppendDataArrayHeader(out, "Float64", "radius", 1);
  AppendValues(out, n, [&](size_t k) { return fmt::format("{}", p.radius[order[k]]); });
  AppendDataArrayFooter(out);
  AppendDataArrayHeader(out, "Float64", "diameter", 1);
  AppendValues(out, n, [&](size_t k) { return fmt::format("{}", 2.0 * p.radius[order[k]]); });
  AppendDataArrayFooter(out);
  AppendDataArrayHeader(out, "Float64", "velocity", 3);
  for (size_t k = 0; k < n; ++k) {
    fmt::format_to(std::back_inserter(out), "          {}\n", Vec3Text(p.velocity[order[k]]));
  }
  AppendDataArrayFooter(out);
  AppendDataArrayHeader(out, "Float64", "speed", 1);
  AppendValues(out, n, [&](size_t k) { return fmt::format("{}", p.velocity[order[k]].norm()); });
  AppendDataArrayFooter(out);
  fmt::format_to(std::back_inserter(out), "      </PointData>\n      <Points>\n");
  AppendDataArrayHeader(out, "Float64", "position", 3);
  for (size_t k = 0; k < n; ++k) {
    fmt::format_to(std::back_inserter(out), "          {}\n", Vec3Text(p.position[order[k]]));
  }
  AppendDataArrayFooter(out);
  fmt::format_to(std::back_inserter(out), "      </Points>\n      <Cells>\n");
  AppendDataArrayHeader(out, "Int64", "connectivity", 1);
  AppendValues(out, n, [](size_t k) { return fmt::format("{}", k); });
  AppendDataArrayFooter(out);
  AppendDataArrayHeader(out, "Int64", "offsets", 1);
  AppendValues(out, n, [](size_t k) { return fmt::format("{}", k + 1); });
  AppendDataArrayFooter(out);
  AppendDataArrayHeader(out, "UInt8", "types", 1);
  AppendValues(out, n, [](size_t) { return std::string("1"); });  // VTK_VERTEX
  AppendDataArrayFooter(out);
  fmt::format_to(std::back_inserter(out), "      </Cells>\n");
  AppendVtuTail(out);
  return WriteFileAtomically(path, fmt::to_string(out));
}

absl::Status WriteWallsVtu(const Simulation& sim, const std::string& path) {
  const std::vector<Wall>& walls = sim.walls();
  size_t points = 0, cells = 0;
  for (const Wall& w : walls) {
    if (w.kind != Wall::Kind::kMesh) continue;
    points += w.vertices.empty() ? w.reference_vertices.size() : w.vertices.size();
    cells += w.triangles.size();
  }
  Buffer out;
  AppendVtuHead(out, points, cells);
  fmt::format_to(std::back_inserter(out), "      <CellData Scalars=\"wall\">\n");
  AppendDataArrayHeader(out, "Int32", "wall", 1);
  {
    std::vector<int> wall_of_cell;
    wall_of_cell.reserve(cells);
    for (size_t w = 0; w < walls.size(); ++w) {
      if (walls[w].kind != Wall::Kind::kMesh) continue;
      wall_of_cell.insert(wall_of_cell.end(), walls[w].triangles.size(), static_cast<int>(w));
    }
    AppendValues(out, cells, [&](size_t k) { return fmt::format("{}", wall_of_cell[k]); });
  }
  AppendDataArrayFooter(out);
  fmt::format_to(std::back_inserter(out), "      </CellData>\n      <Points>\n");
  AppendDataArrayHeader(out, "Float64", "position", 3);
  for (const Wall& w : walls) {
    if (w.kind != Wall::Kind::kMesh) continue;
    const std::vector<Vec3>& v = w.vertices.empty() ? w.reference_vertices : w.vertices;
    for (const Vec3& x : v) fmt::format_to(std::back_inserter(out), "          {}\n", Vec3Text(x));
  }
  AppendDataArrayFooter(out);
  fmt::format_to(std::back_inserter(out), "      </Points>\n      <Cells>\n");
  AppendDataArrayHeader(out, "Int64", "connectivity", 1);
  {
    size_t base = 0;
    for (const Wall& w : walls) {
      if (w.kind != Wall::Kind::kMesh) continue;
      for (const auto& t : w.triangles) {
        fmt::format_to(std::back_inserter(out), "          {} {} {}\n", base + t[0], base + t[1],
                       base + t[2]);
      }
      base += w.vertices.empty() ? w.reference_vertices.size() : w.vertices.size();
    }
  }
  AppendDataArrayFooter(out);
  AppendDataArrayHeader(out, "Int64", "offsets", 1);
  AppendValues(out, cells, [](size_t k) { return fmt::format("{}", 3 * (k + 1)); });
  AppendDataArrayFooter(out);
  AppendDataArrayHeader(out, "UInt8", "types", 1);
  AppendValues(out, cells, [](size_t) { return std::string("5"); });  // VTK_TRIANGLE
  AppendDataArrayFooter(out);
  fmt::format_to(std::back_inserter(out), "      </Cells>\n");
  AppendVtuTail(out);
  return WriteFileAtomically(path, fmt::to_string(out));
}

std::string PvdCollection(const std::vector<std::pair<double, std::string>>& frames) {
  std::string pvd =
      "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\">\n  <Collection>\n";
  for (const auto& [time, file] : frames) {
    pvd += fmt::format("    <DataSet timestep=\"{}\" part=\"0\" file=\"{}\"/>\n", time, file);
  }
  pvd += "  </Collection>\n</VTKFile>\n";
  return pvd;
}

VtkSeries::VtkSeries(std::string directory, double interval)
    : directory_(std::move(directory)), interval_(interval) {
  if (enabled()) std::filesystem::create_directories(directory_);
}

absl::Status VtkSeries::Maybe(const Simulation& sim, bool force) {
  if (!enabled() || (!force && sim.time() < next_)) return absl::OkStatus();
  const std::string particles = fmt::format("particles_{:04d}.vtu", frame_);
  const std::string walls = fmt::format("walls_{:04d}.vtu", frame_);
  const std::filesystem::path dir(directory_);
  if (absl::Status s = WriteParticlesVtu(sim, (dir / particles).string()); !s.ok()) return s;
  if (absl::Status s = WriteWallsVtu(sim, (dir / walls).string()); !s.ok()) return s;
  particle_frames_.push_back({sim.time(), particles});
  wall_frames_.push_back({sim.time(), walls});
  ++frame_;
  next_ = sim.time() + interval_;
  return absl::OkStatus();
}

absl::StatusOr<std::vector<std::string>> VtkSeries::Finish() {
  std::vector<std::string> written;
  if (!enabled()) return written;
  for (auto [name, frames] :
       {std::pair{"particles.pvd", &particle_frames_}, std::pair{"walls.pvd", &wall_frames_}}) {
    const std::string path = (std::filesystem::path(directory_) / name).string();
    if (absl::Status s = WriteFileAtomically(path, PvdCollection(*frames)); !s.ok()) return s;
    written.push_back(path);
  }
  return written;
}

}  // namespace dem
